//! What a replay takes from a log: the launch file and every topic's samples by cycle.

use crate::ReplayError;
use auv_logger::{LogFile, LoggedMessage, LoggedMetadata};
use auv_vocabulary::log_metadata;
use serde::de::DeserializeOwned;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The metadata record of a run's log that holds its launch file.
pub use auv_vocabulary::log_metadata::RUN as RUN_METADATA;

/// A recorded run.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The launch file's text as the run read it.
    pub launch_text: String,
    /// Where the launch file was.
    pub launch_file: PathBuf,
    /// Every topic's samples in file order.
    topics: BTreeMap<String, Vec<Value>>,
}

impl Recording {
    /// Reads the topics `topics` of the log at `path`.
    pub fn open(path: &Path, topics: &[&str]) -> Result<Recording, ReplayError> {
        let log = LogFile::open(path)?;
        let messages = log.messages_on(|topic| topics.contains(&topic))?;
        Recording::from_parts(messages, log.metadata()?)
    }

    /// A recording from a log's messages and metadata records.
    pub fn from_parts(
        messages: Vec<LoggedMessage>,
        metadata: Vec<LoggedMetadata>,
    ) -> Result<Recording, ReplayError> {
        let run = metadata
            .into_iter()
            .find(|m| m.name == RUN_METADATA)
            .ok_or(ReplayError::NoLaunch(log_metadata::LAUNCH_TEXT))?;
        let launch_text = run
            .entries
            .get(log_metadata::LAUNCH_TEXT)
            .cloned()
            .ok_or(ReplayError::NoLaunch(log_metadata::LAUNCH_TEXT))?;
        let launch_file = PathBuf::from(
            run.entries
                .get(log_metadata::LAUNCH_FILE)
                .cloned()
                .unwrap_or_default(),
        );
        let mut topics = BTreeMap::<String, Vec<Value>>::new();
        for m in messages {
            topics.entry(m.topic).or_default().push(m.json);
        }
        Ok(Recording {
            launch_text,
            launch_file,
            topics,
        })
    }

    /// The samples of `topic` in file order (none when the log has no such topic).
    pub fn samples(&self, topic: &str) -> &[Value] {
        self.topics.get(topic).map_or(&[], Vec::as_slice)
    }

    /// The samples of `topic` by cycle, each cycle's in file order.
    pub fn by_cycle(&self, topic: &str) -> Result<BTreeMap<u64, Vec<Value>>, ReplayError> {
        let mut cycles = BTreeMap::<u64, Vec<Value>>::new();
        for (index, sample) in self.samples(topic).iter().enumerate() {
            let cycle =
                sample["header"]["cycle"]
                    .as_u64()
                    .ok_or_else(|| ReplayError::BadSample {
                        topic: topic.to_string(),
                        index,
                        reason: "no header.cycle".to_string(),
                    })?;
            cycles.entry(cycle).or_default().push(sample.clone());
        }
        Ok(cycles)
    }

    /// The first sample of each cycle of `topic` as a `T`. A sample that does not read back as
    /// a `T` (a corrupted one: JSON writes NaN as null) is left out, as the process it was
    /// published to refused it too.
    pub fn first_by_cycle<T: DeserializeOwned>(
        &self,
        topic: &str,
    ) -> Result<BTreeMap<u64, T>, ReplayError> {
        Ok(self
            .by_cycle(topic)?
            .into_iter()
            .filter_map(|(cycle, samples)| {
                let sample = serde_json::from_value(samples.into_iter().next()?).ok()?;
                Some((cycle, sample))
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ipc_types::NavState;
    use serde_json::json;

    fn message(topic: &str, json: Value) -> LoggedMessage {
        LoggedMessage {
            topic: topic.to_string(),
            sequence: 0,
            log_time_ns: 0,
            publish_time_ns: 0,
            json,
        }
    }

    fn run_record() -> LoggedMetadata {
        LoggedMetadata {
            name: RUN_METADATA.to_string(),
            entries: [
                (
                    log_metadata::LAUNCH_TEXT.to_string(),
                    "[mission]\n".to_string(),
                ),
                (
                    log_metadata::LAUNCH_FILE.to_string(),
                    "launch/x.toml".to_string(),
                ),
            ]
            .into(),
        }
    }

    fn nav(cycle: u64, x: f64) -> Value {
        let mut nav = NavState::default();
        nav.header.cycle = cycle;
        nav.position_m[0] = x;
        serde_json::to_value(nav).expect("json")
    }

    /// A recording of `messages` has, per cycle of `auv/nav_state`, the x positions `expected`.
    fn check(messages: Vec<LoggedMessage>, expected: Result<&[(u64, f64)], &str>) {
        let got = Recording::from_parts(messages, vec![run_record()]).and_then(|r| {
            assert_eq!(r.launch_text, "[mission]\n");
            r.first_by_cycle::<NavState>("auv/nav_state")
        });
        match (got, expected) {
            (Ok(navs), Ok(expected)) => {
                let got: Vec<(u64, f64)> =
                    navs.iter().map(|(k, n)| (*k, n.position_m[0])).collect();
                assert_eq!(got, expected);
            }
            (Err(e), Err(part)) => assert!(e.to_string().contains(part), "{e}"),
            (got, expected) => panic!("{got:?}, expected {expected:?}"),
        }
    }

    #[test]
    fn samples_by_cycle() {
        check(vec![], Ok(&[]));
        check(
            vec![
                message("auv/nav_state", nav(0, 1.0)),
                message("auv/guidance", json!({ "header": { "cycle": 0 } })),
                message("auv/nav_state", nav(1, 2.0)),
                // A restarted plant publishes its cycle again: the first one counts.
                message("auv/nav_state", nav(1, 9.0)),
            ],
            Ok(&[(0, 1.0), (1, 2.0)]),
        );
        // A corrupted sample (NaN logged as null) is left out.
        let mut corrupt = nav(2, 0.0);
        corrupt["position_m"][0] = Value::Null;
        check(
            vec![
                message("auv/nav_state", nav(1, 2.0)),
                message("auv/nav_state", corrupt),
            ],
            Ok(&[(1, 2.0)]),
        );
        check(
            vec![message("auv/nav_state", json!({ "x": 1 }))],
            Err("no header.cycle"),
        );
        let none = Recording::from_parts(vec![], vec![]);
        assert!(matches!(none, Err(ReplayError::NoLaunch(_))));
    }
}
