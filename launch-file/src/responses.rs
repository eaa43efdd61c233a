//! What the supervisor does about a process that dies or hangs (`[responses]`), and the faults a
//! launch file injects (`[[faults]]`).

use serde::{Deserialize, Serialize};

/// A child process, as launch files name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Child {
    Plant,
    Sonar,
    Planner,
    Autopilot,
    Logger,
}

impl Child {
    pub fn kind(self) -> ipc_types::ProcessKind {
        use ipc_types::ProcessKind as P;
        match self {
            Child::Plant => P::Plant,
            Child::Sonar => P::Sonar,
            Child::Planner => P::Planner,
            Child::Autopilot => P::Autopilot,
            Child::Logger => P::Logger,
        }
    }
}

/// What to do about a process that died or hung.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// Start it again (at most `max_restarts` times, `backoff_s` after it died); it rejoins at
    /// the cycle in progress. Past the limit the mission is aborted.
    Restart,
    /// Go on without it: the plant holds the last good fin command (then centres the fins),
    /// a stage holds its last good input. A dead plant cannot be done without: it aborts.
    Degrade,
    /// Abort the mission: the plant puts the vehicle in its safe state (rudder amidships, stern
    /// plane to rise, propeller stopped) and the run ends.
    Abort,
}

/// One `[responses.<process>]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Response {
    pub action: Action,
    /// Restarts allowed over the run.
    pub max_restarts: u32,
    /// Wait between the death and the restart, s.
    pub backoff_s: f64,
    /// What `restart` does once the restarts are used up: `abort` (the mission ends in the
    /// safe state) or `degrade` (the run goes on without the process). Left out: `degrade`
    /// for the logger (the vehicle needs no log to fly: the run goes on without one, and its
    /// exit code says the log is incomplete), `abort` for the others.
    pub after_restarts: Option<Action>,
}

impl Response {
    /// What follows the last restart of `process`.
    pub fn after_restarts_of(&self, process: ipc_types::ProcessKind) -> Action {
        self.after_restarts.unwrap_or(match process {
            ipc_types::ProcessKind::Logger => Action::Degrade,
            _ => Action::Abort,
        })
    }
}

/// Default restarts per process and run.
const DEFAULT_MAX_RESTARTS: u32 = 3;
/// Default back-off before a restart, s: enough for the kernel to release the dead process's
/// resources, short against a control period's worth of held commands.
const DEFAULT_BACKOFF_S: f64 = 0.01;

impl Default for Response {
    fn default() -> Self {
        Response {
            action: Action::Restart,
            max_restarts: DEFAULT_MAX_RESTARTS,
            backoff_s: DEFAULT_BACKOFF_S,
            after_restarts: None,
        }
    }
}

/// The `[responses]` section, one table per process; every process restarts by default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Responses {
    pub plant: Response,
    pub sonar: Response,
    pub planner: Response,
    pub autopilot: Response,
    pub logger: Response,
}

impl Responses {
    pub fn of(&self, process: ipc_types::ProcessKind) -> Response {
        use ipc_types::ProcessKind as P;
        match process {
            P::Plant => self.plant,
            P::Sonar => self.sonar,
            P::Planner => self.planner,
            P::Autopilot => self.autopilot,
            P::Logger | P::Supervisor => self.logger,
        }
    }
}

/// A fault to inject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// SIGKILL.
    Kill,
    /// SIGSTOP, then SIGCONT after `duration_s` of wall time.
    Hang,
    /// `latency_s` more per cycle for `duration_s` of simulation time.
    Slow,
    /// The process's output (the plant's: its obstacle truth) spoilt as `value` says for
    /// `duration_s`.
    Corrupt,
    /// The process's output not published for `duration_s`.
    Drop,
}

/// One `[[faults]]` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// Simulation time of the fault, s. In lockstep the run is held at the start of that cycle
    /// while the fault is injected, so the same fault gives the same log.
    pub at_s: f64,
    pub process: Child,
    pub kind: FaultKind,
    /// How long the fault lasts: s of wall time for a hang, of simulation time for the others.
    #[serde(default)]
    pub duration_s: f64,
    /// Extra time per cycle of a slow fault, s.
    #[serde(default)]
    pub latency_s: f64,
    /// How a corrupt fault spoils the output.
    #[serde(default = "default_corruption")]
    pub value: ipc_types::Corruption,
}

fn default_corruption() -> ipc_types::Corruption {
    ipc_types::Corruption::Nan
}
