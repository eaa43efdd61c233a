//! What a replay found: [`ReplayReport`], an exact match or the first [`Divergence`].

use ipc_types::ProcessKind;
use std::fmt;

/// Where the replayed process first did something else than the recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// The topic of the output.
    pub topic: String,
    pub cycle: u64,
    /// Where in the sample, e.g. `heading_cmd_rad` or `tracks[0].position_m[1]`; empty when a
    /// whole sample is missing on one side.
    pub path: String,
    /// The recorded value (JSON), or `none` when the recording has no sample.
    pub recorded: String,
    /// The replayed value (JSON), or `none` when the replay published none.
    pub replayed: String,
}

/// What a replay found.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayReport {
    pub process: ProcessKind,
    /// The replay's run id (its iceoryx2 files' prefix; they are gone when it returns).
    pub run_id: String,
    /// Cycles fed to the process.
    pub cycles: u64,
    /// Output samples compared and found equal.
    pub samples_matched: u64,
    /// The first difference, if any (the replay stops there).
    pub divergence: Option<Divergence>,
}

impl ReplayReport {
    pub fn matched(&self) -> bool {
        self.divergence.is_none()
    }
}

impl fmt::Display for ReplayReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = self.process.name();
        match &self.divergence {
            None => write!(
                f,
                "{name}: exact match: {} samples compared over {} cycles (publish stamps aside)",
                self.samples_matched, self.cycles
            ),
            Some(d) => {
                let path = if d.path.is_empty() {
                    "(sample)"
                } else {
                    &d.path
                };
                write!(
                    f,
                    "{name}: diverges at cycle {} on {} {path}: recorded {}, replayed {} \
                     ({} samples matched before)",
                    d.cycle, d.topic, d.recorded, d.replayed, self.samples_matched
                )
            }
        }
    }
}
