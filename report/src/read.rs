//! A run read back from its logs: [`RunLog`] holds every cycle's samples ([`Cycle`]), the
//! stage timings and the supervisor's events of one run, from a first file and its
//! continuations, each sample once.

use crate::ReportError;
use auv_launch::LaunchFile;
use auv_logger::LogFile;
use auv_vocabulary::log_metadata;
use ipc_types::{
    FinCommand, Guidance, NavState, ObstacleTracks, ObstacleTruth, ProcessKind, StageTiming,
    SupervisorEvent, Topic, Validate,
};
use serde::de::DeserializeOwned;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The name of the metadata record that holds the run's facts (`launch_text`, `mission`, ...).
pub use auv_vocabulary::log_metadata::RUN as RUN_METADATA;

/// The samples of one control cycle, as the metrics read them; a sample the log lacks is `None`.
pub use auv_analysis::Cycle;

/// One run as its logs hold it.
#[derive(Debug, Clone)]
pub struct RunLog {
    /// The files read, first file first.
    pub files: Vec<PathBuf>,
    /// The `run` metadata record of the first file.
    pub metadata: BTreeMap<String, String>,
    /// The launch file the run was started with, from `launch_text`.
    pub launch: LaunchFile,
    /// Every cycle any pipeline sample was logged for.
    pub cycles: BTreeMap<u64, Cycle>,
    /// Stage timings in file order, one per process and cycle.
    pub timings: Vec<StageTiming>,
    /// Supervisor events in file order, each once (a restarted logger records its
    /// predecessor's last events again).
    pub events: Vec<SupervisorEvent>,
    /// Samples seen again in a later file (or twice in one), left out.
    pub duplicates: u64,
    /// Samples that did not decode or failed [`Validate`], per topic, left out as the
    /// supervisor leaves them out.
    pub refused: BTreeMap<String, u64>,
    /// The cycles of the refused per-cycle samples whose header still reads, per topic.
    pub refused_cycles: BTreeMap<String, BTreeSet<u64>>,
}

/// The files a restarted logger wrote after `first`: `<stem>-1.mcap`, `<stem>-2.mcap`, ... as
/// long as they exist.
pub fn continuations(first: &Path) -> Vec<PathBuf> {
    let stem = first
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    (1..)
        .map(|n| first.with_file_name(format!("{stem}-{n}.mcap")))
        .take_while(|p| p.is_file())
        .collect()
}

/// The topics a report reads, each with the index used for de-duplication.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Nav,
    Truth,
    Tracks,
    Guidance,
    Fin,
    Timing(u32),
    Event,
}

fn kind_of(topic: &str) -> Option<Kind> {
    Some(match topic {
        NavState::NAME => Kind::Nav,
        ObstacleTruth::NAME => Kind::Truth,
        ObstacleTracks::NAME => Kind::Tracks,
        Guidance::NAME => Kind::Guidance,
        FinCommand::NAME => Kind::Fin,
        SupervisorEvent::NAME => Kind::Event,
        _ => {
            let (process, _) = StageTiming::instances()
                .into_iter()
                .find(|(_, name)| name == topic)?;
            Kind::Timing(process as u32)
        }
    })
}

impl RunLog {
    /// Reads `files` as one run: the first file's continuations are added when `files` holds
    /// the first file alone. `progress` is told the bytes read after each file.
    pub fn read(
        files: &[PathBuf],
        progress: &mut dyn FnMut(u64, u64),
    ) -> Result<Self, ReportError> {
        let Some(first) = files.first() else {
            return Err(ReportError::NoFile);
        };
        let mut files = files.to_vec();
        if files.len() == 1 {
            files.extend(continuations(first));
        }
        let sizes: Vec<u64> = files
            .iter()
            .map(|f| std::fs::metadata(f).map_or(0, |m| m.len()))
            .collect();
        let total: u64 = sizes.iter().sum();
        let mut run = Builder::default();
        let mut metadata = None;
        let mut done = 0;
        for (file, size) in files.iter().zip(sizes) {
            let log = LogFile::open(file).map_err(|source| ReportError::Log {
                path: file.clone(),
                source,
            })?;
            if metadata.is_none() {
                metadata = log
                    .metadata()
                    .map_err(|source| ReportError::Log {
                        path: file.clone(),
                        source,
                    })?
                    .into_iter()
                    .find(|m| m.name == RUN_METADATA)
                    .map(|m| m.entries);
            }
            run.add_file(file, log.bytes())?;
            done += size;
            progress(done, total);
        }
        let metadata = metadata.ok_or_else(|| ReportError::NoRunMetadata(first.clone()))?;
        let text = metadata
            .get(log_metadata::LAUNCH_TEXT)
            .ok_or_else(|| ReportError::NoRunMetadata(first.clone()))?;
        let name = metadata
            .get(log_metadata::LAUNCH_FILE)
            .map_or_else(|| first.clone(), PathBuf::from);
        let launch = LaunchFile::parse(&name, text).map_err(|e| ReportError::Launch {
            path: first.clone(),
            message: e.to_string(),
        })?;
        Ok(RunLog {
            files,
            metadata,
            launch,
            cycles: run.cycles,
            timings: run.timings,
            events: run.events,
            duplicates: run.duplicates,
            refused: run.refused,
            refused_cycles: run.refused_cycles,
        })
    }

    /// The run's mission name (from the metadata, else the launch file).
    pub fn mission(&self) -> &str {
        self.metadata
            .get(log_metadata::MISSION)
            .map_or(self.launch.mission.name.as_str(), String::as_str)
    }

    /// The run id, when the metadata has one.
    pub fn run_id(&self) -> Option<&str> {
        self.metadata.get(log_metadata::RUN_ID).map(String::as_str)
    }
}

/// Collects samples file by file.
#[derive(Default)]
struct Builder {
    cycles: BTreeMap<u64, Cycle>,
    timings: Vec<StageTiming>,
    events: Vec<SupervisorEvent>,
    seen: BTreeSet<(Kind, u64)>,
    duplicates: u64,
    refused: BTreeMap<String, u64>,
    refused_cycles: BTreeMap<String, BTreeSet<u64>>,
}

impl Builder {
    fn add_file(&mut self, path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
        let stream = mcap::MessageStream::new(bytes).map_err(|e| ReportError::Mcap {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        for message in stream {
            let message = message.map_err(|e| ReportError::Mcap {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
            let Some(kind) = kind_of(&message.channel.topic) else {
                continue;
            };
            self.add(kind, &message.channel.topic, &message.data);
        }
        Ok(())
    }

    /// Decodes and keeps one sample unless it is refused or seen already.
    fn add(&mut self, kind: Kind, topic: &str, data: &[u8]) {
        match kind {
            Kind::Nav => self.keep(kind, topic, data, |c, s: NavState| c.nav = Some(s)),
            Kind::Truth => self.keep(kind, topic, data, |c, s: ObstacleTruth| c.truth = Some(s)),
            Kind::Tracks => self.keep(kind, topic, data, |c, s: ObstacleTracks| c.tracks = Some(s)),
            Kind::Guidance => self.keep(kind, topic, data, |c, s: Guidance| c.guidance = Some(s)),
            Kind::Fin => self.keep(kind, topic, data, |c, s: FinCommand| c.fin = Some(s)),
            Kind::Timing(_) => {
                if let Some(t) = self.decode::<StageTiming>(topic, data) {
                    if self.first_time(kind, t.header.cycle) {
                        self.timings.push(t);
                    }
                }
            }
            Kind::Event => {
                if let Some(e) = self.decode::<SupervisorEvent>(topic, data) {
                    if self.events.contains(&e) {
                        self.duplicates += 1;
                    } else {
                        self.events.push(e);
                    }
                }
            }
        }
    }

    fn keep<T: Topic + DeserializeOwned>(
        &mut self,
        kind: Kind,
        topic: &str,
        data: &[u8],
        put: impl FnOnce(&mut Cycle, T),
    ) {
        let Some(sample) = self.decode::<T>(topic, data) else {
            // A corrupted sample keeps its header readable: the cycle it was of is known.
            if let Some(cycle) = header_cycle(data) {
                self.refused_cycles
                    .entry(topic.to_string())
                    .or_default()
                    .insert(cycle);
            }
            return;
        };
        let cycle = sample.header().cycle;
        if self.first_time(kind, cycle) {
            put(self.cycles.entry(cycle).or_default(), sample);
        }
    }

    fn first_time(&mut self, kind: Kind, cycle: u64) -> bool {
        let new = self.seen.insert((kind, cycle));
        if !new {
            self.duplicates += 1;
        }
        new
    }

    fn decode<T: Validate + DeserializeOwned>(&mut self, topic: &str, data: &[u8]) -> Option<T> {
        match serde_json::from_slice::<T>(data) {
            Ok(sample) if sample.validate().is_ok() => Some(sample),
            _ => {
                *self.refused.entry(topic.to_string()).or_default() += 1;
                None
            }
        }
    }
}

/// `header.cycle` of a JSON sample, if it reads.
fn header_cycle(data: &[u8]) -> Option<u64> {
    serde_json::from_slice::<serde_json::Value>(data)
        .ok()?
        .get("header")?
        .get("cycle")?
        .as_u64()
}

/// The process a stage timing sample is of, if it names one.
pub fn process_of(t: &StageTiming) -> Option<ProcessKind> {
    ProcessKind::from_u32(t.process)
}

#[cfg(test)]
mod tests {
    use super::*;
    use auv_logger::{json_schema_of, McapSink, SinkOptions};
    use ipc_types::Header;

    /// Writes one log per entry of `files` (nav cycles, each a sample; those of `corrupt` with
    /// a NaN position), the first with the `run` record, reads them as one run and checks the
    /// nav cycles, gaps, duplicates and the refused cycles (`corrupt`).
    fn check(
        files: &[&[u64]],
        corrupt: &[u64],
        expect_cycles: &[u64],
        expect_gaps: &[(u64, u64)],
        dups: u64,
    ) {
        let dir = std::env::temp_dir().join(format!("auv-report-read-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("dir");
        let first = dir.join("unit-0.mcap");
        for (i, cycles) in files.iter().enumerate() {
            let path = if i == 0 {
                first.clone()
            } else {
                dir.join(format!("unit-0-{i}.mcap"))
            };
            let mut sink = McapSink::create(&path, SinkOptions::default()).expect("sink");
            let mut run = BTreeMap::new();
            run.insert(log_metadata::MISSION.to_string(), "unit".to_string());
            run.insert(
                log_metadata::LAUNCH_TEXT.to_string(),
                crate::tests::LAUNCH.to_string(),
            );
            sink.add_metadata(RUN_METADATA, run).expect("metadata");
            let nav = sink
                .add_json_topic(
                    NavState::NAME,
                    "auv.NavState.v1",
                    &json_schema_of::<NavState>(),
                )
                .expect("topic");
            for (seq, k) in cycles.iter().enumerate() {
                let mut sample = NavState {
                    header: Header::new(*k, *k as f64 * 0.1),
                    ..NavState::default()
                };
                if corrupt.contains(k) {
                    sample.position_m[0] = f64::NAN;
                }
                sink.write_json(nav, seq as u32, *k, *k, &sample)
                    .expect("write");
            }
            sink.finish().expect("finish");
        }
        let run = RunLog::read(std::slice::from_ref(&first), &mut |_, _| {}).expect("reads");
        let cycles: Vec<u64> = run.cycles.keys().copied().collect();
        assert_eq!(run.files.len(), files.len());
        assert_eq!(cycles, expect_cycles);
        assert_eq!(run.gaps(), expect_gaps);
        assert_eq!(run.duplicates, dups);
        let refused: Vec<u64> = run
            .refused_cycles
            .get(NavState::NAME)
            .map(|ks| ks.iter().copied().collect())
            .unwrap_or_default();
        assert_eq!(refused, corrupt);
        assert_eq!(
            run.refused.get(NavState::NAME).copied().unwrap_or(0),
            corrupt.len() as u64
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn continuations_are_read_as_one_run_each_cycle_once() {
        check(&[&[0, 1, 2]], &[], &[0, 1, 2], &[], 0);
        // A restarted logger's file repeats the newest sample it was handed and leaves a gap.
        check(
            &[&[0, 1, 2], &[2, 5, 6]],
            &[],
            &[0, 1, 2, 5, 6],
            &[(3, 4)],
            1,
        );
        check(&[&[0, 1], &[1, 2], &[2, 3]], &[], &[0, 1, 2, 3], &[], 2);
        // A logger killed before its first flush leaves a first file without samples.
        check(&[&[], &[4, 5]], &[], &[4, 5], &[(0, 3)], 0);
        // A refused sample leaves its cycle out, and says which cycle it was of.
        check(&[&[0, 1, 2, 3]], &[1, 2], &[0, 3], &[(1, 2)], 0);
    }
}
