//! How a run ended ([`RunEnd`]) and what the supervisor saw or did on the way ([`Incident`]).

use ipc_types::ProcessKind;

/// How a run that went to its end ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunEnd {
    /// The last waypoint was reached.
    MissionComplete,
    /// The time limit ran out first.
    TimeLimit,
    /// The planner gave up on a waypoint it kept missing (see the planner's arrival layer).
    WaypointMissed,
    /// The supervisor aborted the mission (a configured response, or restarts used up); the
    /// vehicle ended in its safe state.
    Aborted,
    /// SIGINT or SIGTERM stopped the run: it ends there as at any other end (the logger
    /// finishes its file, the summary and timing are written).
    Interrupted {
        /// The signal, as [`auv_runtime::stop_signal`] gives it.
        signal: Option<i32>,
    },
}

/// Something the supervisor saw or did during the run.
#[derive(Debug, Clone, PartialEq)]
pub struct Incident {
    pub cycle: u64,
    pub kind: u32,
    pub process: ProcessKind,
    pub text: String,
}
