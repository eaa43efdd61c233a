//! The supervisor's decisions, as pure functions of what it knows of the run: when a planned
//! fault is due ([`fault_due`]), which process counts as hung ([`hang_suspect`]), what follows a
//! child's death ([`on_exit`]) and when the run is over ([`finished`]). Each takes the state the
//! engine holds (cycles answered, arrival times, restarts used, the launch file's responses)
//! and returns what to do; the engine (`run`) does the signalling, spawning and publishing. No
//! clock is read here: the present is an argument.

use crate::RunEnd;
use auv_launch::{Action, DeadlineSettings, FaultKind, Response};
use ipc_types::{end_reason, ProcessKind};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// The pipeline stages in the order a cycle passes them; the first that has not answered the
/// current cycle is the one the run waits for.
pub const PIPELINE: [ProcessKind; 4] = [
    ProcessKind::Sonar,
    ProcessKind::Planner,
    ProcessKind::Autopilot,
    ProcessKind::Plant,
];

/// The shortest time the logger may answer nothing before it counts as hung: it is off the
/// control path and runs niced, so a busy machine may keep it waiting longer than a stage.
pub const LOGGER_HANG_MIN: Duration = Duration::from_secs(2);

/// An incomplete cycle goes to the metrics as it is once the navigation state this many cycles
/// later has arrived; in real time the end of the run waits as many periods for late stages.
pub const CYCLES_BEFORE_CLOSING: u64 = 2;

/// A fault of the plan that the supervisor itself injects (a kill or a hang), resolved to its
/// cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedFault {
    pub cycle: u64,
    pub process: ProcessKind,
    pub kind: FaultKind,
    /// How long a hang lasts.
    pub duration: Duration,
}

/// Whether every pipeline stage has answered cycle `k` (a lockstep run is idle before `k + 1`).
pub fn all_answered(answered: &BTreeMap<ProcessKind, u64>, k: u64) -> bool {
    PIPELINE
        .iter()
        .all(|p| answered.get(p).is_some_and(|n| *n > k))
}

/// Whether `fault` is due. In lockstep the run is held at the cycle before the fault's, and the
/// fault comes once every stage has answered that cycle (and, for the logger, once it has
/// written it, so it loses only what it had not flushed); in real time it comes when `elapsed`
/// since the start reaches the fault's cycle.
pub fn fault_due(
    fault: &PlannedFault,
    lockstep: bool,
    answered: &BTreeMap<ProcessKind, u64>,
    elapsed: Duration,
    period: Duration,
) -> bool {
    if lockstep {
        let logger_done = fault.process != ProcessKind::Logger
            || answered
                .get(&ProcessKind::Logger)
                .is_some_and(|n| *n >= fault.cycle);
        fault.cycle == 0 || (all_answered(answered, fault.cycle - 1) && logger_done)
    } else {
        elapsed >= period.saturating_mul(u32::try_from(fault.cycle).unwrap_or(u32::MAX))
    }
}

/// How long a process may answer nothing before it counts as hung: the launch file's lockstep
/// limit in lockstep, `hang_periods` control periods (at least `min_hang_s`) in real time.
pub fn hang_limit(deadlines: &DeadlineSettings, lockstep: bool, period: Duration) -> Duration {
    if lockstep {
        Duration::from_secs_f64(deadlines.lockstep_hang_s)
    } else {
        (period * deadlines.hang_periods).max(Duration::from_secs_f64(deadlines.min_hang_s))
    }
}

/// What the hang check knows of the run.
#[derive(Debug, Clone, Copy)]
pub struct HangView<'a> {
    pub lockstep: bool,
    pub now: Instant,
    /// See [`hang_limit`].
    pub limit: Duration,
    /// No process is expected to have answered anything it received before this (the run was
    /// held for a fault or a restart).
    pub expect_from: Instant,
    /// The children running (a process the run goes on without is not running to hang).
    pub running: &'a [ProcessKind],
    /// Cycles each process has answered.
    pub answered: &'a BTreeMap<ProcessKind, u64>,
    /// When each recent navigation state arrived: from then on its cycle is expected of every
    /// process.
    pub nav_arrival: &'a BTreeMap<u64, Instant>,
    /// Processes already reported hung (until they answer again).
    pub hung: &'a [(ProcessKind, Instant)],
}

/// The process that counts as hung, if one does: it has not answered the next cycle
/// [`HangView::limit`] after that cycle's navigation state arrived (the logger
/// [`LOGGER_HANG_MIN`] at least), and it is not already reported. In lockstep the first stage
/// that has not answered holds everyone behind it, so only it (or the logger) is suspect; in
/// real time the others go on with held inputs, so any child is.
pub fn hang_suspect(view: &HangView) -> Option<ProcessKind> {
    let overdue = |p: &ProcessKind| {
        if !view.running.contains(p) {
            return false;
        }
        let next = view.answered.get(p).copied().unwrap_or(0);
        let Some(arrived) = view.nav_arrival.get(&next) else {
            return false;
        };
        let since = (*arrived).max(view.expect_from);
        let limit = if *p == ProcessKind::Logger {
            view.limit.max(LOGGER_HANG_MIN)
        } else {
            view.limit
        };
        view.now.saturating_duration_since(since) > limit && !view.hung.iter().any(|(h, _)| h == p)
    };
    if view.lockstep {
        let first_waiting = PIPELINE.iter().copied().find(|p| {
            let next = view.answered.get(p).copied().unwrap_or(0);
            view.nav_arrival.contains_key(&next)
        });
        first_waiting
            .filter(overdue)
            .or_else(|| Some(ProcessKind::Logger).filter(overdue))
    } else {
        ProcessKind::CHILDREN.iter().copied().find(overdue)
    }
}

/// What follows the death of a child.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExitResponse {
    /// Start it again after the back-off.
    Restart { backoff: Duration },
    /// Its restarts are used up and the run goes on without it.
    GoOnWithout { max_restarts: u32 },
    /// Its restarts are used up: abort the mission into the safe state.
    AbortRestartsUsedUp { max_restarts: u32 },
    /// Abort the mission into the safe state.
    Abort,
    /// Nothing: a stage the run degrades without (its readers hold their last good input).
    Degrade,
}

/// What follows the death of `process`, whose configured response is `response`, after
/// `restarts_used` restarts. Without a plant there is no vehicle to degrade: a plant that is
/// not restarted aborts the mission.
pub fn on_exit(response: &Response, process: ProcessKind, restarts_used: u32) -> ExitResponse {
    match response.action {
        Action::Restart if restarts_used < response.max_restarts => ExitResponse::Restart {
            backoff: Duration::from_secs_f64(response.backoff_s),
        },
        Action::Restart => match response.after_restarts_of(process) {
            Action::Degrade => ExitResponse::GoOnWithout {
                max_restarts: response.max_restarts,
            },
            _ => ExitResponse::AbortRestartsUsedUp {
                max_restarts: response.max_restarts,
            },
        },
        Action::Degrade if process != ProcessKind::Plant => ExitResponse::Degrade,
        Action::Degrade | Action::Abort => ExitResponse::Abort,
    }
}

/// How a run whose plant reported `reason` at its last cycle ended.
pub fn run_end(reason: u32) -> RunEnd {
    match reason {
        end_reason::ABORTED => RunEnd::Aborted,
        end_reason::MISSION_COMPLETE => RunEnd::MissionComplete,
        end_reason::WAYPOINT_MISSED => RunEnd::WaypointMissed,
        _ => RunEnd::TimeLimit,
    }
}

/// Whether a run whose plant reported its last cycle `last` for `reason` is over: aborted at
/// once; otherwise once sonar, planner and autopilot have answered `last` and the metrics have
/// had every cycle up to it (`next_cycle` is the next cycle they would get), or, in real time,
/// once `since_end` has passed [`CYCLES_BEFORE_CLOSING`] periods (a stage that is down or late
/// is not waited for).
pub fn finished(
    (last, reason): (u64, u32),
    answered: &BTreeMap<ProcessKind, u64>,
    next_cycle: u64,
    lockstep: bool,
    since_end: Duration,
    period: Duration,
) -> bool {
    let stages_done = [
        ProcessKind::Sonar,
        ProcessKind::Planner,
        ProcessKind::Autopilot,
    ]
    .iter()
    .all(|p| answered.get(p).is_some_and(|n| *n > last));
    let waited_enough = !lockstep && since_end > period * CYCLES_BEFORE_CLOSING as u32;
    reason == end_reason::ABORTED || (stages_done && next_cycle > last) || waited_enough
}

#[cfg(test)]
mod tests;
