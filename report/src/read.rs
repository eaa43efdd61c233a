//! A run read back from its logs: [`RunLog`] holds every cycle's samples ([`Cycle`]), the
//! stage timings and the supervisor's events of one run, from a first file and its
//! continuations, each sample once.

use crate::ReportError;
use auv_analysis::RunSetup;
use auv_logger::LogFile;
use auv_vocabulary::log_metadata;
use ipc_types::{ProcessKind, StageTiming, SupervisorEvent, Topic, TopicVisitor, Validate};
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
    /// What the run's numbers are computed with, as the run recorded it (`run_setup`).
    pub setup: RunSetup,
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

/// How one topic instance's messages are kept: `Builder::add` for the topic's type.
type Keep = fn(&mut Builder, usize, &str, &[u8]);

/// The topics a report reads: those whose samples belong to a cycle (`Cycle::takes`), every
/// stage's timing and the supervisor's events, from `ipc_types::for_each_topic`. Each instance
/// has its index in the table, which de-duplication keys on.
struct Routes(BTreeMap<String, (usize, Keep)>);

impl TopicVisitor for Routes {
    type Error = std::convert::Infallible;
    fn visit<T: Topic>(&mut self) -> Result<(), Self::Error> {
        let read = Cycle::takes::<T>() || is::<T, StageTiming>() || is::<T, SupervisorEvent>();
        if read {
            for (_, name) in T::instances() {
                let index = self.0.len();
                self.0.insert(name, (index, Builder::add::<T>));
            }
        }
        Ok(())
    }
}

fn is<T: 'static, U: 'static>() -> bool {
    std::any::TypeId::of::<T>() == std::any::TypeId::of::<U>()
}

fn routes() -> Routes {
    let mut routes = Routes(BTreeMap::new());
    match ipc_types::for_each_topic(&mut routes) {
        Ok(()) => routes,
        Err(never) => match never {},
    }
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
        let mut run = Builder::new();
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
            .get(log_metadata::RUN_SETUP)
            .ok_or_else(|| ReportError::NoRunMetadata(first.clone()))?;
        let setup = serde_json::from_str(text).map_err(|e| ReportError::Setup {
            path: first.clone(),
            message: e.to_string(),
        })?;
        Ok(RunLog {
            files,
            metadata,
            setup,
            cycles: run.cycles,
            timings: run.timings,
            events: run.events,
            duplicates: run.duplicates,
            refused: run.refused,
            refused_cycles: run.refused_cycles,
        })
    }

    /// The run's mission name (from the metadata, else the run's setup).
    pub fn mission(&self) -> &str {
        self.metadata
            .get(log_metadata::MISSION)
            .map_or(self.setup.mission.as_str(), String::as_str)
    }

    /// The run id, when the metadata has one.
    pub fn run_id(&self) -> Option<&str> {
        self.metadata.get(log_metadata::RUN_ID).map(String::as_str)
    }
}

/// Collects samples file by file.
struct Builder {
    routes: Routes,
    cycles: BTreeMap<u64, Cycle>,
    timings: Vec<StageTiming>,
    events: Vec<SupervisorEvent>,
    seen: BTreeSet<(usize, u64)>,
    duplicates: u64,
    refused: BTreeMap<String, u64>,
    refused_cycles: BTreeMap<String, BTreeSet<u64>>,
}

impl Builder {
    fn new() -> Builder {
        Builder {
            routes: routes(),
            cycles: BTreeMap::new(),
            timings: Vec::new(),
            events: Vec::new(),
            seen: BTreeSet::new(),
            duplicates: 0,
            refused: BTreeMap::new(),
            refused_cycles: BTreeMap::new(),
        }
    }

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
            let Some(&(index, keep)) = self.routes.0.get(&message.channel.topic) else {
                continue;
            };
            keep(self, index, &message.channel.topic, &message.data);
        }
        Ok(())
    }

    /// Decodes and keeps one sample of instance `index` of topic `T` unless it is refused or
    /// seen already.
    fn add<T: Topic + DeserializeOwned>(&mut self, index: usize, topic: &str, data: &[u8]) {
        let Some(sample) = self.decode::<T>(topic, data) else {
            // A corrupted per-cycle sample keeps its header readable: the cycle it was of is
            // known.
            if Cycle::takes::<T>() {
                if let Some(cycle) = header_cycle(data) {
                    self.refused_cycles
                        .entry(topic.to_string())
                        .or_default()
                        .insert(cycle);
                }
            }
            return;
        };
        let any: &dyn std::any::Any = &sample;
        if let Some(event) = any.downcast_ref::<SupervisorEvent>() {
            if self.events.contains(event) {
                self.duplicates += 1;
            } else {
                self.events.push(*event);
            }
            return;
        }
        let cycle = sample.header().cycle;
        if !self.first_time(index, cycle) {
            return;
        }
        if let Some(timing) = any.downcast_ref::<StageTiming>() {
            self.timings.push(*timing);
        } else {
            self.cycles.entry(cycle).or_default().feed(&sample);
        }
    }

    fn first_time(&mut self, index: usize, cycle: u64) -> bool {
        let new = self.seen.insert((index, cycle));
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
    use ipc_types::{Header, NavState};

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
            let launch =
                auv_launch::LaunchFile::parse(Path::new("unit.toml"), crate::tests::LAUNCH)
                    .expect("launch");
            run.insert(
                log_metadata::RUN_SETUP.to_string(),
                serde_json::to_string(&launch.run_setup()).expect("setup"),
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
