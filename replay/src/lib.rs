//! `auv_replay` replays one process of the stack against a recorded log: [`replay`] starts a
//! fresh instance of the process (the same executable, `auv child NAME`, configured from the
//! launch file the log holds, or a changed one: [`ReplayOptions::launch`],
//! [`ReplayOptions::set`]), plays the supervisor and the upstream publishers by publishing the
//! recorded inputs of every cycle through the runtime, and compares each output with the
//! recorded one ([`first_difference`]), ignoring wall-clock stamps (`header.publish_ns`; timing
//! samples are not compared). The answer is a [`ReplayReport`]: an exact match with the number
//! of samples compared, or the first [`Divergence`] (cycle, field path, both values).
//!
//! The pure parts, tested without IPC: [`Recording`] (the log's inputs and outputs per cycle),
//! [`first_difference`] and [`apply_settings`] (`key.path=value` edits of a launch file). Every
//! failure is a [`ReplayError`].

mod compare;
mod driver;
mod recording;
mod settings;

pub use compare::{compare_cycle, first_difference, without_stamps, Difference};
pub use driver::{replay, ReplayOptions};
pub use recording::{Recording, RUN_METADATA};
pub use settings::apply_settings;

use ipc_types::ProcessKind;
use std::fmt;

/// The processes that can be replayed: the stages, each driven by the navigation state and its
/// upstream stage's output.
pub const REPLAYABLE: [ProcessKind; 3] = [
    ProcessKind::Sonar,
    ProcessKind::Planner,
    ProcessKind::Autopilot,
];

/// Why a replay could not be done (a divergence is not an error: see [`ReplayReport`]).
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("reading the log: {0}")]
    Log(#[from] auv_logger::LogError),
    #[error("the log has no `{RUN_METADATA}` metadata record with `{0}`")]
    NoLaunch(&'static str),
    #[error("{0}")]
    Launch(String),
    #[error("--set {setting}: {reason}")]
    Setting { setting: String, reason: String },
    #[error("`{0}` cannot be replayed (only sonar, planner and autopilot)")]
    NotReplayable(String),
    #[error("the log holds no `{0}` samples")]
    NothingRecorded(String),
    #[error("{topic} sample {index} of the log does not read back: {reason}")]
    BadSample {
        topic: String,
        index: usize,
        reason: String,
    },
    #[error("IPC: {0}")]
    Runtime(#[from] auv_runtime::RuntimeError),
    #[error("starting {process}: {reason}")]
    Spawn { process: String, reason: String },
    #[error("{process} ended during the replay at cycle {cycle}: {how}")]
    ChildEnded {
        process: String,
        cycle: u64,
        how: String,
    },
    #[error("{process} answered nothing for cycle {cycle} within {seconds} s")]
    NoAnswer {
        process: String,
        cycle: u64,
        seconds: f64,
    },
    #[error("interrupted")]
    Interrupted,
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("the run's iceoryx2 folder: {0}")]
    Root(#[from] auv_runtime::RootError),
}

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
