//! [`ReplayError`]: why a replay could not be done.

use auv_vocabulary::log_metadata::RUN as RUN_METADATA;

/// Why a replay could not be done (a divergence is not an error: see
/// [`ReplayReport`](crate::ReplayReport)).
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
