//! The run engine: everything the supervisor knows and decides while a run goes on, as a state
//! machine fed with what happened and answering with what to do.
//!
//! [`Engine`] holds the run's state (the cycles each process answered, the samples of the open
//! cycles, the metrics and timing, the faults still planned, the processes stopped, hung or
//! restarted, the order given to the run). It is fed events (a sample, a timing sample, a
//! child's death, a restarted child that joined, the time passing) and answers each with
//! [`Effect`]s: an order to publish, an incident or a deadline miss to publish, a signal to a
//! child, a restart to carry out. It reads no clock (the present is an argument), opens no
//! topic and starts no process: `run` does that and feeds it back what came of it, so every
//! decision is unit-tested cycle by cycle without a process or a clock. The decisions
//! themselves are the pure functions of [`crate::decide`].

use crate::decide::{self, ExitResponse, PlannedFault, CYCLES_BEFORE_CLOSING};
use crate::{Incident, RunEnd};
use auv_analysis::timing::{Miss, MissEvent, MissEvents, TimingReport, TimingSummary};
use auv_analysis::{Cycle, Metrics, Summary};
use auv_launch::child::Restart;
use auv_launch::{Action, ClockMode, FaultKind, LaunchFile, Responses};
use auv_plant::ResumePoint;
use ipc_types::{
    end_reason, event_kind, Header, NavState, ProcessKind, RunControl, StageTiming,
    SupervisorEvent, Topic,
};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

mod observe;
mod respond;
#[cfg(test)]
mod tests;

/// A signal the engine sends a child.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// SIGKILL: an injected kill, a hung process to restart, a newcomer that did not join.
    Kill,
    /// SIGSTOP: an injected hang.
    Stop,
    /// SIGCONT: the end of an injected hang.
    Continue,
}

/// What the engine asks of the IO around it, in order.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    /// Publish the run's order as it now stands.
    Order(RunControl),
    /// Publish (and log) an incident; the engine keeps it for the outcome too.
    Incident(SupervisorEvent),
    /// Publish a deadline-miss event.
    Miss(SupervisorEvent),
    /// Signal the child.
    Signal(ProcessKind, Signal),
    /// Wait until the child has ended, at most `within`; with `answer`, then tell the engine of
    /// every child that has ([`Engine::exited`]).
    Reap {
        process: ProcessKind,
        within: Duration,
        answer: bool,
    },
    /// Start the child again once `backoff` has passed, as [`Engine::restart_begins`] and what
    /// follows it say.
    Restart {
        process: ProcessKind,
        backoff: Duration,
    },
}

/// How a restarted child's start went.
#[derive(Debug, Clone, PartialEq)]
pub enum Joined {
    /// It joined: every service has its publisher and subscribers again.
    Yes,
    /// It (or another child) ended while it joined, or a stop came: its death, if it is one,
    /// is reported as any other.
    Ended,
    /// It did not join within `timeout`; still missing: the services named.
    TimedOut { timeout: Duration, missing: String },
}

/// What a restart starts the child with.
#[derive(Debug, Clone)]
pub struct RestartPlan {
    /// The restart's number (1 for the first of this process).
    pub count: u32,
    /// Its configuration's restart part.
    pub restart: Restart,
    /// A log the dead logger left, to finish before the new one starts.
    pub recover: Option<PathBuf>,
}

/// What the engine needs to know to follow a run, beside the launch file.
#[derive(Debug, Clone)]
pub struct EngineOptions {
    /// How long the run may go without a cycle closing or a timing sample before it is stuck.
    pub stall_timeout: Duration,
    /// How long a child may take to exit after SIGKILL (or SIGTERM) before it is given up on.
    pub stop_grace: Duration,
    /// The logger's first file.
    pub first_log: PathBuf,
}

/// Everything the supervisor holds while a run goes on (see the module's documentation).
pub struct Engine {
    lockstep: bool,
    period_s: f64,
    responses: Responses,
    hang_limit: Duration,
    stall_timeout: Duration,
    stop_grace: Duration,
    /// In lockstep, a cycle the run is held at until the logger has written it (see
    /// [`Self::held_until`]).
    logger_hold: Option<u64>,
    order: RunControl,
    metrics: Metrics,
    timing: TimingReport,
    /// The deadline-miss events, at most [`MISS_EVENTS_PER_S`] a second per process.
    miss_events: MissEvents,
    /// Misses seen since the last [`Self::drained`].
    misses: Vec<Miss>,
    /// Timing samples since the last [`Self::drained`]: who, which cycle, whether it dropped
    /// its output.
    drops: Vec<(ProcessKind, u64, bool)>,
    got_timing: bool,
    /// The samples of the cycles not yet handed to the metrics, boxed: a cycle's samples are
    /// kilobytes, and a map node moves its values on every insert and removal.
    pending: BTreeMap<u64, Box<Cycle>>,
    /// The next cycle to hand to the metrics.
    next_cycle: u64,
    last_header: Header,
    /// The newest navigation state: where a restarted plant resumes.
    last_nav: Option<NavState>,
    /// The plant's last cycle and why it ended there.
    end: Option<(u64, u32)>,
    /// When the engine learnt of the end.
    end_seen: Option<Instant>,
    /// Cycles each process has reported, and when it last did.
    answered: BTreeMap<ProcessKind, u64>,
    last_report: BTreeMap<ProcessKind, Instant>,
    restarts: BTreeMap<ProcessKind, u32>,
    faults: Vec<PlannedFault>,
    /// In-process faults (slow, corrupt, drop) to log when their cycle comes.
    announced: Vec<(u64, ProcessKind, String)>,
    /// Refused samples reported so far per topic, and the cycle of the last report.
    seen_rejected: BTreeMap<&'static str, (u64, Option<u64>)>,
    /// Processes whose last timing said they dropped their output.
    dropping: BTreeMap<ProcessKind, bool>,
    /// Processes stopped by an injected hang and when to let them go on.
    stopped: Vec<(ProcessKind, Instant)>,
    /// Processes reported hung, and when, until they report again.
    hung: Vec<(ProcessKind, Instant)>,
    /// When each recent navigation state arrived: from then on its cycle is expected of every
    /// process.
    nav_arrival: BTreeMap<u64, Instant>,
    /// No process is expected to have answered anything it received before this (the run was
    /// held for a fault or a restart).
    expect_from: Instant,
    /// When iceoryx2 was last asked for dead nodes.
    dead_node_check: Instant,
    /// When a cycle last closed or a timing sample came, or a fault, death, restart, hang or
    /// dead node moved the run.
    last_progress: Instant,
    log_paths: Vec<PathBuf>,
    incidents: Vec<Incident>,
    started_at: Instant,
}

/// Deadline misses published one by one per process and second; the rest of the second's go
/// out in one event. Above 50 Hz a stage can miss more deadlines than this.
pub const MISS_EVENTS_PER_S: u32 = 50;

/// How often iceoryx2 is asked for the run's dead nodes.
pub const DEAD_NODE_CHECK: Duration = Duration::from_millis(500);

impl Engine {
    /// The engine of a run of `launch` that starts `now`.
    pub fn new(launch: &LaunchFile, options: EngineOptions, now: Instant) -> Engine {
        let period_s = launch.control_period_s();
        let lockstep = launch.mission.clock == ClockMode::Lockstep;
        let mut faults: Vec<PlannedFault> = launch
            .faults
            .iter()
            .filter(|f| matches!(f.kind, FaultKind::Kill | FaultKind::Hang))
            .map(|f| PlannedFault {
                cycle: (f.at_s / period_s).round() as u64,
                process: f.process.kind(),
                kind: f.kind,
                duration: Duration::from_secs_f64(f.duration_s),
            })
            .collect();
        faults.sort_by_key(|f| f.cycle);
        let mut announced: Vec<(u64, ProcessKind, String)> = launch
            .faults
            .iter()
            .filter(|f| !matches!(f.kind, FaultKind::Kill | FaultKind::Hang))
            .map(|f| {
                let cycle = (f.at_s / period_s).round() as u64;
                let what = match f.kind {
                    FaultKind::Slow => format!("slow by {} ms", f.latency_s * 1e3),
                    FaultKind::Corrupt => match f.value {
                        ipc_types::Corruption::Nan => "corruption (NaN)".to_string(),
                        ipc_types::Corruption::OutOfRange => {
                            "corruption (out of range)".to_string()
                        }
                    },
                    _ => "drop".to_string(),
                };
                let text = format!(
                    "injected {what} of {} at cycle {cycle} for {} s",
                    f.process.kind().name(),
                    f.duration_s
                );
                (cycle, f.process.kind(), text)
            })
            .collect();
        announced.sort_by_key(|a| a.0);
        let period = Duration::from_secs_f64(period_s);
        Engine {
            lockstep,
            period_s,
            responses: launch.responses,
            hang_limit: decide::hang_limit(&launch.deadlines, lockstep, period),
            stall_timeout: options.stall_timeout,
            stop_grace: options.stop_grace,
            logger_hold: None,
            order: RunControl {
                run_until_cycle: u64::MAX,
                ..RunControl::default()
            },
            metrics: Metrics::new(launch.metrics_setup()),
            timing: TimingReport::new(launch.deadlines.budgets(period_s)),
            miss_events: MissEvents::new(MISS_EVENTS_PER_S),
            misses: Vec::new(),
            drops: Vec::new(),
            got_timing: false,
            pending: BTreeMap::new(),
            next_cycle: 0,
            last_header: Header::default(),
            last_nav: None,
            end: None,
            end_seen: None,
            answered: BTreeMap::new(),
            last_report: BTreeMap::new(),
            restarts: BTreeMap::new(),
            faults,
            announced,
            seen_rejected: BTreeMap::new(),
            dropping: BTreeMap::new(),
            stopped: Vec::new(),
            hung: Vec::new(),
            nav_arrival: BTreeMap::new(),
            expect_from: now,
            dead_node_check: now,
            last_progress: now,
            log_paths: vec![options.first_log],
            incidents: Vec::new(),
            started_at: now,
        }
    }

    fn period(&self) -> Duration {
        Duration::from_secs_f64(self.period_s)
    }

    /// How long a process may answer nothing before it counts as hung.
    pub fn hang_limit(&self) -> Duration {
        self.hang_limit
    }

    /// The next cycle the metrics would get: how far the run has come.
    pub fn next_cycle(&self) -> u64 {
        self.next_cycle
    }

    /// The log files, in order (a restarted logger goes on in a new file).
    pub fn log_paths(&self) -> &[PathBuf] {
        &self.log_paths
    }

    /// The cycle the run stands at: the newest navigation state's.
    fn current_cycle(&self) -> u64 {
        self.last_nav.map_or(0, |n| n.header.cycle)
    }

    fn order_effect(&mut self) -> Effect {
        self.order.header = Header::new(self.last_header.cycle, self.last_header.sim_time_s);
        Effect::Order(self.order)
    }

    fn event(
        &self,
        cycle: u64,
        kind: u32,
        process: ProcessKind,
        value: f64,
        text: &str,
    ) -> SupervisorEvent {
        SupervisorEvent::new(
            Header::new(cycle, cycle as f64 * self.period_s),
            kind,
            process,
            value,
            text,
        )
    }

    /// Records an incident at the current cycle.
    fn incident(&mut self, kind: u32, process: ProcessKind, value: f64, text: String) -> Effect {
        let cycle = self.current_cycle();
        let event = self.event(cycle, kind, process, value, &text);
        self.incidents.push(Incident {
            cycle,
            kind,
            process,
            text,
        });
        Effect::Incident(event)
    }

    /// Every child has joined: the run starts `now`. In lockstep it is held at cycle 0 until
    /// the logger has written it: a subscriber connects to a publisher when it first reads, and
    /// a lockstep loop could otherwise fill a buffer the logger has not connected to yet, whose
    /// samples no wait can save.
    pub fn started(&mut self, run: &str, now: Instant) -> Vec<Effect> {
        self.started_at = now;
        self.last_progress = now;
        let text = format!("run {run} started");
        let mut effects =
            vec![self.incident(event_kind::RUN_STARTED, ProcessKind::Supervisor, 0.0, text)];
        if self.lockstep {
            self.logger_hold = Some(0);
            self.order.run_until_cycle = self.held_until();
        }
        self.order.started = 1;
        effects.push(self.order_effect());
        effects
    }

    /// Releases a lockstep run held for the logger once the logger has written the held cycle,
    /// or when there is no logger to wait for (it is not `running`: it died, or it hangs and
    /// the launch file lets the run go on without it).
    pub fn release_logger(&mut self, running: &[ProcessKind]) -> Vec<Effect> {
        let logger = ProcessKind::Logger;
        let released = self.logger_hold.is_some_and(|hold| {
            self.answered.get(&logger).is_some_and(|n| *n > hold)
                || !running.contains(&logger)
                || self.hung.iter().any(|(p, _)| *p == logger)
        });
        if !released {
            return Vec::new();
        }
        self.logger_hold = None;
        if self.order.aborted != 0 {
            return Vec::new();
        }
        self.order.run_until_cycle = self.held_until();
        vec![self.order_effect()]
    }

    /// How the run ended, once the plant has reported its last cycle and every stage answered
    /// it (in real time a stage that is down or late is not waited for beyond a few periods).
    /// Whatever is still open then goes to the metrics as it is.
    pub fn finished(&mut self, now: Instant) -> Option<RunEnd> {
        let end = self.end?;
        let end_seen = *self.end_seen.get_or_insert(now);
        let done = decide::finished(
            end,
            &self.answered,
            self.next_cycle,
            self.lockstep,
            now.saturating_duration_since(end_seen),
            self.period(),
        );
        if !done {
            return None;
        }
        for (_, samples) in std::mem::take(&mut self.pending) {
            self.close_cycle(&samples);
        }
        Some(decide::run_end(end.1))
    }

    /// Whether the run has gone [`EngineOptions::stall_timeout`] without moving: the cycle it
    /// is stuck after, if it has.
    pub fn stalled(&self, now: Instant) -> Option<(Duration, u64)> {
        (now.saturating_duration_since(self.last_progress) > self.stall_timeout)
            .then(|| (self.stall_timeout, self.next_cycle.saturating_sub(1)))
    }

    /// The run ended as `end`: the deadline misses still held back go out, then the end.
    pub fn ended(&mut self, end: RunEnd) -> Vec<Effect> {
        let (kind, text) = match end {
            RunEnd::MissionComplete => (event_kind::MISSION_COMPLETE, "mission complete"),
            RunEnd::WaypointMissed => (
                event_kind::WAYPOINT_MISSED,
                "the planner gave up on a waypoint it kept missing",
            ),
            RunEnd::TimeLimit => (event_kind::TIME_LIMIT, "time limit reached"),
            RunEnd::Aborted => (
                event_kind::RUN_ABORTED,
                "mission aborted; vehicle in its safe state",
            ),
            RunEnd::Interrupted { .. } => (event_kind::RUN_INTERRUPTED, "stopped by a signal"),
        };
        let held = self.miss_events.flush();
        let mut effects: Vec<Effect> = self.misses_published(held).collect();
        effects.push(self.incident(kind, ProcessKind::Supervisor, 0.0, text.to_string()));
        effects
    }

    /// The logger could not finish the log (`why`).
    pub fn log_unfinished(&mut self, why: &str) -> Effect {
        let text = format!("the logger did not finish the log ({why})");
        self.incident(event_kind::PROCESS_EXITED, ProcessKind::Logger, 0.0, text)
    }

    /// The run's summary, cycles answered, timing and incidents.
    pub fn results(
        &self,
    ) -> (
        Summary,
        BTreeMap<ProcessKind, u64>,
        TimingSummary,
        Vec<Incident>,
    ) {
        (
            self.metrics.summary(),
            self.answered.clone(),
            self.timing.summary(),
            self.incidents.clone(),
        )
    }

    /// The last cycle a lockstep run may go to: the [`Self::barrier`], or before it the cycle
    /// the run waits at for the logger.
    fn held_until(&self) -> u64 {
        self.logger_hold
            .map_or(self.barrier(), |h| h.min(self.barrier()))
    }

    /// The cycle before the next planned fault: a lockstep run is held there while the fault is
    /// injected.
    fn barrier(&self) -> u64 {
        self.faults
            .first()
            .map_or(u64::MAX, |f| f.cycle.saturating_sub(1))
    }

    /// Where a restarted plant resumes: the newest navigation state.
    fn resume_point(&self) -> Option<ResumePoint> {
        self.last_nav.map(|n| ResumePoint {
            cycle: n.header.cycle,
            position_m: n.position_m,
            euler_rad: n.euler_rad,
            velocity_body_mps: n.velocity_body_mps,
            rates_body_radps: n.rates_body_radps,
            rudder_rad: n.rudder_rad,
            stern_rad: n.stern_rad,
            propeller_radps: n.propeller_radps,
        })
    }

    /// The configured response to a hang or death of `process`.
    fn action_of(&self, process: ProcessKind) -> Action {
        self.responses.of(process).action
    }
}
