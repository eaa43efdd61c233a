//! [`ProcessKind`]: the processes of a run, their names and their order in the control loop.

use serde::{Deserialize, Serialize};

/// The processes of a run. The discriminant is what
/// [`StageTiming::process`](crate::StageTiming::process) and
/// [`SupervisorEvent::process`](crate::SupervisorEvent::process) carry; in JSON (reports,
/// summaries) a process is its [`ProcessKind::name`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u32)]
pub enum ProcessKind {
    Supervisor = 0,
    Plant = 1,
    Sonar = 2,
    Planner = 3,
    Autopilot = 4,
    Logger = 5,
}

impl ProcessKind {
    /// The five processes the supervisor spawns, in start order.
    pub const CHILDREN: [ProcessKind; 5] = [
        ProcessKind::Logger,
        ProcessKind::Plant,
        ProcessKind::Sonar,
        ProcessKind::Planner,
        ProcessKind::Autopilot,
    ];

    /// Short name used in logs, node names and the timing report.
    pub const fn name(self) -> &'static str {
        match self {
            ProcessKind::Supervisor => "supervisor",
            ProcessKind::Plant => "plant",
            ProcessKind::Sonar => "sonar",
            ProcessKind::Planner => "planner",
            ProcessKind::Autopilot => "autopilot",
            ProcessKind::Logger => "logger",
        }
    }

    /// File name of the process's executable.
    pub const fn binary(self) -> &'static str {
        match self {
            ProcessKind::Supervisor => "auv-supervisor",
            ProcessKind::Plant => "auv-plant",
            ProcessKind::Sonar => "auv-sonar",
            ProcessKind::Planner => "auv-planner",
            ProcessKind::Autopilot => "auv-autopilot",
            ProcessKind::Logger => "auv-logger",
        }
    }

    /// The process that consumes this one's main output in the control loop.
    pub const fn downstream(self) -> Option<ProcessKind> {
        match self {
            ProcessKind::Plant => Some(ProcessKind::Sonar),
            ProcessKind::Sonar => Some(ProcessKind::Planner),
            ProcessKind::Planner => Some(ProcessKind::Autopilot),
            ProcessKind::Autopilot => Some(ProcessKind::Plant),
            ProcessKind::Logger | ProcessKind::Supervisor => None,
        }
    }

    pub fn from_u32(value: u32) -> Option<ProcessKind> {
        [
            ProcessKind::Supervisor,
            ProcessKind::Plant,
            ProcessKind::Sonar,
            ProcessKind::Planner,
            ProcessKind::Autopilot,
            ProcessKind::Logger,
        ]
        .into_iter()
        .find(|p| *p as u32 == value)
    }
}
