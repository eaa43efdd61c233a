//! One run of a launch file: services, children, the monitoring loop, fault injection and
//! responses, and the orderly stop.

use crate::children::{ChildProcess, Programs};
use crate::config::{child_config, Restart, RunContext};
use crate::decide::{self, ExitResponse, PlannedFault, CYCLES_BEFORE_CLOSING};
use auv_analysis::timing::{MissEvent, MissEvents, TimingReport, TimingSummary};
use auv_analysis::{Cycle, Metrics, Summary};
use auv_launch::{Action, ClockMode, FaultKind, LaunchFile};
use auv_plant::ResumePoint;
use auv_runtime::{
    cleanup_run, observer_behind, stop_requested, wait_any, wait_any_through_stop, Input, Node,
    Output, RunId, RuntimeError, Services, WaitOutcome, Wakeable,
};
use ipc_types::{
    end_reason, event_kind, FinCommand, Guidance, Header, NavState, ObstacleTracks, ObstacleTruth,
    ProcessKind, RunControl, StageTiming, SupervisorEvent, Topic,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod follow;
mod lifecycle;
mod respond;

/// Told the run's id and every child's pid once all have joined.
pub type StartedHook = fn(&RunId, &[(ProcessKind, u32)]);

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub programs: Programs,
    /// The run's id; a fresh one when `None`.
    pub run_id: Option<RunId>,
    /// How long the children may take to join, wall time.
    pub startup_timeout: Duration,
    /// How long the run may go without completing a cycle before it is declared stuck.
    pub stall_timeout: Duration,
    /// How long a child may take to exit after SIGTERM before it is killed.
    pub stop_grace: Duration,
    /// The same for the logger, which finishes its file first (a long run on a loaded machine
    /// can take seconds to compress and index).
    pub logger_grace: Duration,
    /// Called once every child has joined, with each child's pid.
    pub on_started: Option<StartedHook>,
    /// The build identity every child executable must carry (see [`Programs::other_build`]);
    /// `None`: not checked.
    pub build_id: Option<auv_runtime::BuildId>,
}

impl RunOptions {
    pub fn new(programs: Programs) -> RunOptions {
        RunOptions {
            programs,
            run_id: None,
            startup_timeout: Duration::from_secs(10),
            stall_timeout: Duration::from_secs(10),
            stop_grace: Duration::from_secs(5),
            logger_grace: Duration::from_secs(60),
            on_started: None,
            build_id: None,
        }
    }
}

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

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub run_id: RunId,
    pub end: RunEnd,
    pub summary: Summary,
    /// The log files, in order (a restarted logger goes on in a new file).
    pub log_paths: Vec<PathBuf>,
    /// Wall time from the start command to the end of the last cycle.
    pub wall_time: Duration,
    /// Cycles each child reported.
    pub cycles_per_process: BTreeMap<ProcessKind, u64>,
    /// Execution times, latencies and deadline misses.
    pub timing: TimingSummary,
    /// Deaths, hangs, restarts, injected faults and aborts (deadline misses are in `timing`).
    pub incidents: Vec<Incident>,
    /// False when the run ended without a logger to finish the log (it died, and its
    /// response let the run go on without it), or the logger could not finish it: the log
    /// stops where the logger did.
    pub log_complete: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("process binary {} not found (build it: cargo build --release --workspace)", .0.display())]
    MissingBinary(PathBuf),
    #[error("process binary {} is not of this supervisor's build (rebuild both: cargo build --release --workspace)", .0.display())]
    OtherBuild(PathBuf),
    #[error("starting {process}: {reason}")]
    Spawn {
        process: &'static str,
        reason: String,
    },
    #[error("{process} ended during the run ({status})")]
    ChildExited {
        process: &'static str,
        status: String,
    },
    #[error("the run did not start within {0:?}; still waiting for {1}")]
    StartupTimeout(Duration, String),
    #[error("no cycle completed for {0:?}; stuck after cycle {1}")]
    Stall(Duration, u64),
    #[error("interrupted")]
    Interrupted,
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    #[error("{0}")]
    Config(String),
}

/// Removes the run's iceoryx2 files when dropped, whatever happened.
struct RunFiles(RunId);

impl Drop for RunFiles {
    fn drop(&mut self) {
        if let Err(e) = cleanup_run(&self.0) {
            tracing::warn!(run = %self.0, error = %e, "cleaning up the run's files failed");
        }
    }
}

/// What one [`Supervisor::drain`] read.
struct Drained {
    /// A cycle closed or a timing sample came.
    moved: bool,
    /// Navigation states read: how far behind the loop the supervisor's poll is.
    nav_samples: usize,
}

/// The supervisor's view of the topics.
struct Watch {
    nav: Input<NavState>,
    truth: Input<ObstacleTruth>,
    tracks: Input<ObstacleTracks>,
    guidance: Input<Guidance>,
    fin: Input<FinCommand>,
    timing: Vec<Input<StageTiming>>,
}

/// Everything the supervisor holds while a run goes on.
struct Supervisor<'a> {
    launch: &'a LaunchFile,
    launch_path: &'a Path,
    launch_text: &'a str,
    options: &'a RunOptions,
    /// The machine the children are placed on, with the CPU this run's loop claimed.
    machine: auv_launch::Machine,
    run_id: RunId,
    node: Node,
    services: Services,
    control: Output<RunControl>,
    /// In lockstep, a cycle the run is held at until the logger has written it (see
    /// [`Self::held_until`]).
    logger_hold: Option<u64>,
    order: RunControl,
    events: Output<SupervisorEvent>,
    watch: Watch,
    children: Vec<ChildProcess>,
    metrics: Metrics,
    timing: TimingReport,
    /// The deadline-miss events, at most [`MISS_EVENTS_PER_S`] a second per process.
    miss_events: MissEvents,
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
    /// When the supervisor learnt of the end.
    end_seen: Option<Instant>,
    /// Cycles each process has reported, and when it last did (wall time).
    answered: BTreeMap<ProcessKind, u64>,
    last_report: BTreeMap<ProcessKind, Instant>,
    restarts: BTreeMap<ProcessKind, u32>,
    faults: Vec<PlannedFault>,
    /// In-process faults (slow, corrupt, drop) to log when their cycle comes.
    announced: Vec<(u64, ProcessKind, String)>,
    /// Refused samples reported so far per topic, and the cycle of the last report.
    seen_rejected: BTreeMap<&'static str, (u64, Option<u64>)>,
    /// Processes whose last timing said they dropped their output.
    dropping: BTreeMap<&'static str, bool>,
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
    log_paths: Vec<PathBuf>,
    incidents: Vec<Incident>,
    started_at: Instant,
}

/// Runs `launch` (read from `launch_path`, whose text is `launch_text`) to its end.
pub fn run(
    launch: &LaunchFile,
    launch_path: &Path,
    launch_text: &str,
    options: &RunOptions,
) -> Result<RunOutcome, RunError> {
    if let Some(missing) = options.programs.missing() {
        return Err(RunError::MissingBinary(missing));
    }
    if let Some(other) = options
        .build_id
        .and_then(|id| options.programs.other_build(&id))
    {
        return Err(RunError::OtherBuild(other));
    }
    auv_runtime::install_stop_handlers()
        .map_err(|e| RunError::Config(format!("signal handlers: {e}")))?;
    let run_id = options.run_id.clone().unwrap_or_else(RunId::generate);
    // Runs whose supervisor was killed left their files: they go first.
    for stale in auv_runtime::sweep_stale_runs() {
        tracing::info!(run = %stale, "removed the files of a run whose supervisor is gone");
    }
    // Declared first so it is dropped last: after the children are gone and the node closed.
    let _files = RunFiles(run_id.clone());
    auv_runtime::claim_run(&run_id)
        .map_err(|e| RunError::Config(format!("claiming the run's folder: {e}")))?;
    // A lockstep loop claims a CPU of its own, held until the run ends.
    let mut machine = auv_launch::Machine::this();
    let claim = launch
        .realtime
        .claims_loop_cpu(&machine, launch.mission.clock)
        .then(|| crate::cpu_claim::CpuClaim::first_free_among(machine.cpus.iter().copied()))
        .flatten();
    machine.lockstep_loop_cpu = claim.as_ref().map(|c| c.cpu());
    // The supervisor itself goes where the automatic placement puts it (beside the logger).
    let own = launch
        .realtime
        .placed(ProcessKind::Supervisor, &machine, launch.mission.clock);
    match own.apply() {
        Ok(warnings) => warnings.iter().for_each(|w| tracing::warn!("{w}")),
        Err(e) => tracing::warn!("placing the supervisor: {e}"),
    }
    // Held until the run ends; the kernel drops it if the supervisor dies first.
    let _idle_poll = launch
        .realtime
        .holds_idle_poll(launch.mission.clock)
        .then(|| match auv_runtime::WakeLatencyBound::hold(0) {
            Ok(bound) => Some(bound),
            Err(e) => {
                tracing::warn!(
                    "keeping idle CPUs polling ({}): {e}; they sleep as usual",
                    auv_runtime::CPU_WAKE_LATENCY_DEVICE
                );
                None
            }
        });
    let mut supervisor =
        Supervisor::new(launch, launch_path, launch_text, options, run_id, machine)?;
    auv_runtime::restrict_to_owner(&supervisor.run_id)
        .map_err(|e| RunError::Config(format!("restricting the run's shared memory: {e}")))?;
    let result = supervisor.run();
    if result.is_err() {
        supervisor.stop_all();
    }
    result
}

impl<'a> Supervisor<'a> {
    fn lockstep(&self) -> bool {
        self.launch.mission.clock == ClockMode::Lockstep
    }

    fn period(&self) -> Duration {
        Duration::from_secs_f64(self.launch.control_period_s())
    }

    /// How long a process may answer nothing before it counts as hung.
    fn hang_limit(&self) -> Duration {
        decide::hang_limit(&self.launch.deadlines, self.lockstep(), self.period())
    }

    fn publish_order(&mut self) -> Result<(), RunError> {
        self.order.header = Header::new(self.last_header.cycle, self.last_header.sim_time_s);
        self.control.publish(&self.order)?;
        Ok(())
    }

    /// Records and logs an incident at the current cycle.
    fn incident(
        &mut self,
        kind: u32,
        process: ProcessKind,
        value: f64,
        text: String,
    ) -> Result<(), RunError> {
        let cycle = self.last_nav.map_or(0, |n| n.header.cycle);
        tracing::info!(process = process.name(), cycle, "{text}");
        self.events.publish(&SupervisorEvent::new(
            Header::new(cycle, cycle as f64 * self.launch.control_period_s()),
            kind,
            process,
            value,
            &text,
        ))?;
        self.incidents.push(Incident {
            cycle,
            kind,
            process,
            text,
        });
        Ok(())
    }

    fn run(&mut self) -> Result<RunOutcome, RunError> {
        for kind in ProcessKind::CHILDREN {
            self.spawn(kind, &Restart::default())?;
        }
        self.wait_for_join(self.options.startup_timeout)?;
        if let Some(report) = self.options.on_started {
            let pids: Vec<(ProcessKind, u32)> =
                self.children.iter().map(|c| (c.kind, c.pid())).collect();
            report(&self.run_id, &pids);
        }
        self.started_at = Instant::now();
        let text = format!("run {} started", self.run_id);
        self.incident(event_kind::RUN_STARTED, ProcessKind::Supervisor, 0.0, text)?;
        if self.lockstep() {
            // Held at cycle 0 until the logger has written it: a subscriber connects to a
            // publisher when it first reads, and a lockstep loop could otherwise fill a
            // buffer the logger has not connected to yet, whose samples no wait can save.
            self.logger_hold = Some(0);
            self.order.run_until_cycle = self.held_until();
        }
        self.order.started = 1;
        self.publish_order()?;
        let end = self.follow()?;
        let wall_time = self.started_at.elapsed();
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
        self.publish_misses(held)?;
        self.incident(kind, ProcessKind::Supervisor, 0.0, text.to_string())?;
        // The logger first: every sample is published by now, and it drains its queues on
        // SIGTERM.
        let logger = self.stop_logger(self.options.logger_grace)?;
        self.stop_all();
        // A logger that could not finish its file (a full disk at the end) leaves the run's
        // outcome as it was: the summary still goes out, and the exit code says the log is
        // incomplete.
        if let Some(Err(why)) = &logger {
            let text = format!("the logger did not finish the log ({why})");
            self.incident(event_kind::PROCESS_EXITED, ProcessKind::Logger, 0.0, text)?;
        }
        Ok(RunOutcome {
            run_id: self.run_id.clone(),
            end,
            summary: self.metrics.summary(),
            log_paths: self.log_paths.clone(),
            wall_time,
            cycles_per_process: self.answered.clone(),
            timing: self.timing.summary(),
            incidents: self.incidents.clone(),
            log_complete: matches!(logger, Some(Ok(()))),
        })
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
}

/// Deadline misses published one by one per process and second; the rest of the second's go
/// out in one event. Above 50 Hz a stage can miss more deadlines than this.
const MISS_EVENTS_PER_S: u32 = 50;

/// How often iceoryx2 is asked for the run's dead nodes.
const DEAD_NODE_CHECK: Duration = Duration::from_millis(500);
