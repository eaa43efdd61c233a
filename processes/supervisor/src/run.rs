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
    fn new(
        launch: &'a LaunchFile,
        launch_path: &'a Path,
        launch_text: &'a str,
        options: &'a RunOptions,
        run_id: RunId,
        machine: auv_launch::Machine,
    ) -> Result<Supervisor<'a>, RunError> {
        let node = Node::with_settings(
            ProcessKind::Supervisor,
            &run_id,
            auv_runtime::ProcessSettings {
                poll_interval_s: crate::config::observer_poll_interval_s(launch),
                ..Default::default()
            },
        )?;
        let mut services = Services::default();
        node.create_every_topic(&mut services)?;
        let control = node.publisher::<RunControl>()?;
        let events = node.publisher::<SupervisorEvent>()?;
        let watch = Watch {
            nav: node.subscriber()?,
            truth: node.subscriber()?,
            tracks: node.subscriber()?,
            guidance: node.subscriber()?,
            fin: node.subscriber()?,
            timing: ProcessKind::CHILDREN
                .iter()
                .map(|p| node.subscriber_of::<StageTiming>(*p))
                .collect::<Result<_, _>>()?,
        };
        let period_s = launch.control_period_s();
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
        let log_path = launch
            .logger
            .dir
            .join(format!("{}-{}.mcap", launch.mission.name, run_id));
        Ok(Supervisor {
            launch,
            launch_path,
            launch_text,
            options,
            machine,
            node,
            services,
            control,
            order: RunControl {
                run_until_cycle: u64::MAX,
                ..RunControl::default()
            },
            logger_hold: None,
            events,
            watch,
            children: Vec::new(),
            metrics: Metrics::new(launch.metrics_setup()),
            timing: TimingReport::new(launch.deadlines.budgets(period_s)),
            miss_events: MissEvents::new(MISS_EVENTS_PER_S),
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
            expect_from: Instant::now(),
            dead_node_check: Instant::now(),
            log_paths: vec![log_path],
            incidents: Vec::new(),
            started_at: Instant::now(),
            run_id,
        })
    }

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

    fn config_of(&self, process: ProcessKind, restart: &Restart) -> Result<String, RunError> {
        let context = RunContext {
            launch: self.launch,
            run: &self.run_id,
            log_path: &self.log_paths[0],
            launch_path: self.launch_path,
            launch_text: self.launch_text,
            machine: &self.machine,
        };
        child_config(&context, process, restart).map_err(RunError::Config)
    }

    fn spawn(&mut self, kind: ProcessKind, restart: &Restart) -> Result<(), RunError> {
        let config = self.config_of(kind, restart)?;
        let child = ChildProcess::spawn(&self.options.programs, kind, &self.run_id, &config)
            .map_err(|reason| RunError::Spawn {
                process: kind.name(),
                reason,
            })?;
        tracing::debug!(process = kind.name(), pid = child.pid(), "started");
        self.children.retain(|c| c.kind != kind);
        self.children.push(child);
        Ok(())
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

    /// Stops the logger (SIGTERM, SIGKILL after `grace`) and reads on until it has gone: while
    /// it writes what it still had queued it publishes a timing sample per cycle, and in
    /// lockstep each of those would wait for room in our full buffers until it gave up. `None`
    /// without a logger; otherwise how it ended.
    fn stop_logger(&mut self, grace: Duration) -> Result<Option<Result<(), String>>, RunError> {
        /// Longest sleep between two reads while the logger finishes.
        const POLL: Duration = Duration::from_millis(5);
        let Some(index) = self
            .children
            .iter()
            .position(|c| c.kind == ProcessKind::Logger)
        else {
            return Ok(None);
        };
        self.children[index].signal(libc::SIGTERM);
        let deadline = Instant::now() + grace;
        while !self.children[index].has_exited() {
            let now = Instant::now();
            if now >= deadline {
                // Out of time: no more waiting on the logger.
                break;
            }
            self.drain()?;
            let mut wakeables: Vec<&dyn Wakeable> = vec![&self.children[index]];
            wakeables.extend(self.watch.timing.iter().map(|t| t as &dyn Wakeable));
            // Through a stop request: a run stopped by a signal still lets the logger finish.
            wait_any_through_stop(&wakeables, POLL.min(deadline - now))?;
        }
        let logger = &mut self.children[index];
        let status = match logger.exited() {
            Some(status) => Some(status),
            None => logger.stop(grace.min(Duration::from_secs(1))),
        };
        Ok(Some(match status {
            Some(s) if s.success() => Ok(()),
            other => Err(logger.describe_end(other)),
        }))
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

    /// Waits until every service has its publisher and subscribers, watching for children that
    /// die.
    fn wait_for_join(&mut self, timeout: Duration) -> Result<(), RunError> {
        /// How often the service counts are read while children start.
        const POLL: Duration = Duration::from_millis(2);
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(index) = self.children.iter_mut().position(|c| c.has_exited()) {
                let child = &mut self.children[index];
                let status = child.exited();
                return Err(RunError::ChildExited {
                    process: child.kind.name(),
                    status: child.describe_end(status),
                });
            }
            let missing = self.services.missing();
            if missing.is_empty() {
                return Ok(());
            }
            if Instant::now() >= deadline {
                return Err(RunError::StartupTimeout(timeout, missing.join(", ")));
            }
            let watches: Vec<&dyn Wakeable> =
                self.children.iter().map(|c| c as &dyn Wakeable).collect();
            if wait_any(&watches, Some(POLL))? == WaitOutcome::Stop {
                return Err(RunError::Interrupted);
            }
        }
    }

    /// Follows the run until the plant reports its last cycle and every stage has answered it.
    fn follow(&mut self) -> Result<RunEnd, RunError> {
        /// Longest sleep between checks of the children.
        const TICK: Duration = Duration::from_millis(20);
        let mut last_progress = Instant::now();
        // Lockstep runs go as fast as they can: show how far, in cycles of the time limit.
        let mut bar = self.lockstep().then(|| {
            let cycles = self.launch.mission.time_limit_s / self.launch.control_period_s();
            auv_console::progress::Progress::new(cycles.ceil() as u64, "lockstep run", "cycles")
        });
        loop {
            let drained = self.drain()?;
            if drained.moved {
                last_progress = Instant::now();
            }
            if let Some(bar) = &mut bar {
                bar.set(self.next_cycle);
            }
            // Released once the logger has written the held cycle, or when there is no logger
            // to wait for (it died, or hangs and the launch file lets the run go on without it).
            let logger = ProcessKind::Logger;
            let released = self.logger_hold.is_some_and(|hold| {
                self.answered.get(&logger).is_some_and(|n| *n > hold)
                    || !self.children.iter().any(|c| c.kind == logger)
                    || self.hung.iter().any(|(p, _)| *p == logger)
            });
            if released {
                self.logger_hold = None;
                if self.order.aborted == 0 {
                    self.order.run_until_cycle = self.held_until();
                    self.publish_order()?;
                }
            }
            if let Some(end) = self.finished() {
                return Ok(end);
            }
            if self.inject_due_faults()? {
                last_progress = Instant::now();
            }
            if self.check_dead_nodes()? {
                last_progress = Instant::now();
            }
            if self.handle_exits()? || self.resume_hangs()? || self.detect_hangs()? {
                last_progress = Instant::now();
            }
            if last_progress.elapsed() > self.options.stall_timeout {
                return Err(RunError::Stall(
                    self.options.stall_timeout,
                    self.next_cycle.saturating_sub(1),
                ));
            }
            if observer_behind(drained.nav_samples) && !stop_requested() {
                // Behind the loop: read on rather than sleep while it fills the buffers.
                continue;
            }
            let tick = TICK
                .min(self.hang_limit())
                .min(self.node.settings().poll_interval().unwrap_or(TICK));
            let w = &self.watch;
            let mut wakeables: Vec<&dyn Wakeable> = vec![&w.nav, &w.truth, &w.guidance, &w.fin];
            wakeables.extend(w.timing.iter().map(|t| t as &dyn Wakeable));
            wakeables.extend(self.children.iter().map(|c| c as &dyn Wakeable));
            if wait_any(&wakeables, Some(tick))? == WaitOutcome::Stop {
                // The run ends here, and like any other end.
                return Ok(RunEnd::Interrupted {
                    signal: auv_runtime::stop_signal(),
                });
            }
        }
    }

    /// Publishes deadline-miss events.
    fn publish_misses(&mut self, events: Vec<MissEvent>) -> Result<(), RunError> {
        for event in events {
            let (cycle, process, seconds, text) = match event {
                // The time taken, s; for a command that never came, the deadline it missed.
                MissEvent::One(miss) => (
                    miss.cycle,
                    miss.process,
                    miss.took_ns.unwrap_or(miss.budget_ns) as f64 / 1e9,
                    miss.to_string(),
                ),
                MissEvent::Many(batch) => (
                    batch.first_cycle,
                    batch.process,
                    batch.worst_ns.unwrap_or(0) as f64 / 1e9,
                    batch.to_string(),
                ),
            };
            self.events.publish(&SupervisorEvent::new(
                Header::new(cycle, cycle as f64 * self.launch.control_period_s()),
                event_kind::DEADLINE_MISS,
                process,
                seconds,
                &text,
            ))?;
        }
        Ok(())
    }

    /// Reads everything queued.
    fn drain(&mut self) -> Result<Drained, RunError> {
        let (pending, timing) = (&mut self.pending, &mut self.timing);
        let mut misses = Vec::new();
        let last_nav = &mut self.last_nav;
        let nav_arrival = &mut self.nav_arrival;
        let arrived = Instant::now();
        let nav_samples = self.watch.nav.receive_each(|s| {
            nav_arrival.entry(s.header.cycle).or_insert(arrived);
            misses.extend(timing.observe_nav(s.header.cycle, s.header.publish_ns));
            pending.entry(s.header.cycle).or_default().nav = Some(*s);
            if last_nav.is_none_or(|n| n.header.cycle <= s.header.cycle) {
                *last_nav = Some(*s);
            }
        })?;
        self.watch
            .truth
            .receive_each(|s| pending.entry(s.header.cycle).or_default().truth = Some(*s))?;
        self.watch
            .guidance
            .receive_each(|s| pending.entry(s.header.cycle).or_default().guidance = Some(*s))?;
        self.watch
            .fin
            .receive_each(|s| pending.entry(s.header.cycle).or_default().fin = Some(*s))?;
        self.watch
            .tracks
            .receive_each(|s| pending.entry(s.header.cycle).or_default().tracks = Some(*s))?;
        let (answered, end, last_report) =
            (&mut self.answered, &mut self.end, &mut self.last_report);
        let now = Instant::now();
        let mut got_timing = false;
        let mut drops: Vec<(ProcessKind, u64, bool)> = Vec::new();
        for input in &mut self.watch.timing {
            got_timing |= input.receive_each(|t| {
                misses.extend(timing.observe_stage(t));
                if let Some(kind) = ProcessKind::from_u32(t.process) {
                    let dropped = t.flags & ipc_types::timing_flags::OUTPUT_DROPPED != 0;
                    drops.push((kind, t.header.cycle, dropped));
                    let count = answered.entry(kind).or_default();
                    *count = (*count).max(t.header.cycle + 1);
                    last_report.insert(kind, now);
                    if kind == ProcessKind::Plant && t.end_reason != end_reason::NONE {
                        *end = Some((t.header.cycle, t.end_reason));
                    }
                }
            })? > 0;
        }
        let now_ns = auv_runtime::monotonic_ns();
        let mut events = self.miss_events.due(now_ns);
        for miss in misses {
            events.extend(self.miss_events.admit(miss, now_ns));
        }
        self.hung
            .retain(|(p, at)| last_report.get(p).is_none_or(|t| t <= at));
        self.publish_misses(events)?;
        self.report_faults(&drops)?;
        // Arrival times older than every process's next cycle are no longer needed.
        let oldest = ProcessKind::CHILDREN
            .iter()
            .map(|p| self.answered.get(p).copied().unwrap_or(0))
            .min()
            .unwrap_or(0);
        self.nav_arrival = self.nav_arrival.split_off(&oldest);
        let mut progressed = false;
        // A cycle goes to the metrics when its four samples are there, or, short of them (a
        // stage skipped it or was down), once the navigation state two cycles later is.
        let newest_nav = self.last_nav.map_or(0, |n| n.header.cycle);
        while let Some((&cycle, samples)) = self.pending.first_key_value() {
            let complete = samples.complete();
            let closed = newest_nav >= cycle + CYCLES_BEFORE_CLOSING;
            if !complete && !closed {
                break;
            }
            if let Some(samples) = self.pending.remove(&cycle) {
                self.close_cycle(*samples);
            }
            self.next_cycle = cycle + 1;
            progressed = true;
        }
        Ok(Drained {
            moved: progressed || got_timing,
            nav_samples,
        })
    }

    /// Hands a cycle's samples to the metrics.
    fn close_cycle(&mut self, samples: Cycle) {
        if self.metrics.observe_cycle(&samples) {
            if let Some(nav) = samples.nav {
                self.last_header = nav.header;
            }
        }
    }

    /// Logs in-process faults as their cycle comes, refused samples and dropped outputs.
    fn report_faults(&mut self, drops: &[(ProcessKind, u64, bool)]) -> Result<(), RunError> {
        let current = self.last_nav.map_or(0, |n| n.header.cycle);
        while self.announced.first().is_some_and(|a| a.0 <= current) {
            let (cycle, process, text) = self.announced.remove(0);
            self.incident(event_kind::FAULT_INJECTED, process, cycle as f64, text)?;
        }
        let rejected = [
            (
                NavState::NAME,
                ProcessKind::Plant,
                self.watch.nav.rejected(),
            ),
            (
                ObstacleTruth::NAME,
                ProcessKind::Plant,
                self.watch.truth.rejected(),
            ),
            (
                ObstacleTracks::NAME,
                ProcessKind::Sonar,
                self.watch.tracks.rejected(),
            ),
            (
                Guidance::NAME,
                ProcessKind::Planner,
                self.watch.guidance.rejected(),
            ),
            (
                FinCommand::NAME,
                ProcessKind::Autopilot,
                self.watch.fin.rejected(),
            ),
        ];
        // The first refused sample of a topic is reported at once, later ones at most once a
        // second of simulation time, with their count.
        let every = (1.0 / self.launch.control_period_s()).ceil() as u64;
        for (topic, publisher, count) in rejected {
            let (seen, reported_at) = self.seen_rejected.entry(topic).or_insert((0, None));
            let due = reported_at.is_none_or(|at| current >= at + every);
            if count > *seen && due {
                let new = count - *seen;
                *seen = count;
                *reported_at = Some(current);
                let text = format!(
                    "{} published {new} invalid sample(s) on {topic}",
                    publisher.name()
                );
                self.incident(event_kind::INVALID_OUTPUT, publisher, new as f64, text)?;
            }
        }
        for (process, cycle, dropped) in drops {
            let was = self
                .dropping
                .insert(process.name(), *dropped)
                .unwrap_or(false);
            if *dropped && !was {
                let text = format!("{} dropped its output from cycle {cycle}", process.name());
                self.incident(event_kind::OUTPUT_DROPPED, *process, *cycle as f64, text)?;
            }
        }
        Ok(())
    }

    /// How the run ended, once the plant has reported its last cycle and every stage answered it
    /// (in real time a stage that is down or late is not waited for beyond a few periods).
    fn finished(&mut self) -> Option<RunEnd> {
        let end = self.end?;
        let end_seen = *self.end_seen.get_or_insert_with(Instant::now);
        let done = decide::finished(
            end,
            &self.answered,
            self.next_cycle,
            self.lockstep(),
            end_seen.elapsed(),
            self.period(),
        );
        if !done {
            return None;
        }
        // Whatever is still open goes to the metrics as it is.
        for (_, samples) in std::mem::take(&mut self.pending) {
            self.close_cycle(*samples);
        }
        Some(decide::run_end(end.1))
    }

    /// Injects the faults whose time has come; true when one was.
    fn inject_due_faults(&mut self) -> Result<bool, RunError> {
        let Some(fault) = self.faults.first().cloned() else {
            return Ok(false);
        };
        let due = decide::fault_due(
            &fault,
            self.lockstep(),
            &self.answered,
            self.started_at.elapsed(),
            self.period(),
        );
        if !due {
            return Ok(false);
        }
        self.faults.remove(0);
        let text = format!(
            "injected {:?} of {} at cycle {}",
            fault.kind,
            fault.process.name(),
            fault.cycle
        )
        .to_lowercase();
        self.incident(
            event_kind::FAULT_INJECTED,
            fault.process,
            fault.cycle as f64,
            text,
        )?;
        if let Some(child) = self.children.iter_mut().find(|c| c.kind == fault.process) {
            match fault.kind {
                FaultKind::Kill => child.signal(libc::SIGKILL),
                FaultKind::Hang => {
                    child.signal(libc::SIGSTOP);
                    self.stopped
                        .push((fault.process, Instant::now() + fault.duration));
                }
                // The process injects these itself (its settings carry them).
                FaultKind::Slow | FaultKind::Corrupt | FaultKind::Drop => {}
            }
        }
        if fault.kind == FaultKind::Kill {
            // Deal with the death now, so a lockstep run goes on from a known state.
            if let Some(child) = self.children.iter_mut().find(|c| c.kind == fault.process) {
                child.wait_for(self.options.stop_grace);
            }
            self.handle_exits()?;
        }
        if self.lockstep() {
            self.order.run_until_cycle = self.held_until();
            self.publish_order()?;
        }
        self.expect_from = Instant::now();
        Ok(true)
    }

    /// Lets processes stopped by an injected hang go on when their time is up.
    fn resume_hangs(&mut self) -> Result<bool, RunError> {
        let now = Instant::now();
        let due: Vec<ProcessKind> = self
            .stopped
            .iter()
            .filter(|(_, until)| *until <= now)
            .map(|(p, _)| *p)
            .collect();
        self.stopped.retain(|(_, until)| *until > now);
        for process in &due {
            if let Some(child) = self.children.iter_mut().find(|c| c.kind == *process) {
                child.signal(libc::SIGCONT);
            }
        }
        Ok(!due.is_empty())
    }

    /// Finds a process that has not answered a cycle `hang_periods` control periods after the
    /// cycle's navigation state arrived, and applies its response. True when one was found.
    fn detect_hangs(&mut self) -> Result<bool, RunError> {
        let limit = self.hang_limit();
        let now = Instant::now();
        let running: Vec<ProcessKind> = self.children.iter().map(|c| c.kind).collect();
        let suspect = decide::hang_suspect(&decide::HangView {
            lockstep: self.lockstep(),
            now,
            limit,
            expect_from: self.expect_from,
            running: &running,
            answered: &self.answered,
            nav_arrival: &self.nav_arrival,
            hung: &self.hung,
        });
        let Some(process) = suspect else {
            return Ok(false);
        };
        self.hung.push((process, now));
        let text = format!(
            "{} answered nothing for {} ms",
            process.name(),
            limit.as_millis()
        );
        self.incident(event_kind::PROCESS_HUNG, process, limit.as_secs_f64(), text)?;
        match self.launch.responses.of(process).action {
            Action::Restart => {
                // A hung process is killed, then restarted like a dead one.
                if let Some(child) = self.children.iter_mut().find(|c| c.kind == process) {
                    child.signal(libc::SIGKILL);
                    child.wait_for(self.options.stop_grace);
                }
                self.stopped.retain(|(p, _)| *p != process);
                self.handle_exits()?;
            }
            Action::Degrade => {}
            Action::Abort => self.abort(process)?,
        }
        Ok(true)
    }

    /// Asks iceoryx2 for dead nodes of the run (at most every [`DEAD_NODE_CHECK`]): a process
    /// that is not a child of this supervisor (a tool attached to the run) is seen dying only
    /// this way. Its resources are cleaned up; true when there were any.
    fn check_dead_nodes(&mut self) -> Result<bool, RunError> {
        if self.dead_node_check.elapsed() < DEAD_NODE_CHECK {
            return Ok(false);
        }
        self.dead_node_check = Instant::now();
        // A child's death is handled through its pidfd first; what is left is someone else's.
        if self.children.iter_mut().any(|c| c.has_exited()) {
            return Ok(false);
        }
        let dead = self.node.dead_nodes();
        if dead.is_empty() {
            return Ok(false);
        }
        let cleaned = self.node.cleanup_dead_nodes();
        let text = format!(
            "iceoryx2 reports dead node(s) {}; {cleaned} cleaned up",
            dead.join(", ")
        );
        self.incident(
            event_kind::PROCESS_EXITED,
            ProcessKind::Supervisor,
            cleaned as f64,
            text,
        )?;
        Ok(true)
    }

    /// Applies the response to every child that has exited; true when one had.
    fn handle_exits(&mut self) -> Result<bool, RunError> {
        let mut any = false;
        while let Some(index) = self.children.iter_mut().position(|c| c.has_exited()) {
            any = true;
            let mut child = self.children.remove(index);
            let kind = child.kind;
            let status = child.exited();
            let text = format!("{} died ({})", kind.name(), child.describe_end(status));
            drop(child);
            self.incident(event_kind::PROCESS_EXITED, kind, 0.0, text)?;
            let response = self.launch.responses.of(kind);
            let used = self.restarts.get(&kind).copied().unwrap_or(0);
            match decide::on_exit(&response, kind, used) {
                ExitResponse::Restart { backoff } => self.restart(kind, backoff)?,
                ExitResponse::GoOnWithout { max_restarts } => {
                    let text = format!(
                        "{} used up its {max_restarts} restarts: the run goes on without it{}",
                        kind.name(),
                        if kind == ProcessKind::Logger {
                            " (the log ends here)"
                        } else {
                            ""
                        }
                    );
                    self.incident(event_kind::PROCESS_EXITED, kind, 0.0, text)?;
                }
                ExitResponse::AbortRestartsUsedUp { max_restarts } => {
                    let text = format!("{} used up its {max_restarts} restarts", kind.name());
                    self.incident(event_kind::RUN_ABORTED, kind, 0.0, text)?;
                    self.abort(kind)?;
                }
                ExitResponse::Degrade => {}
                ExitResponse::Abort => self.abort(kind)?,
            }
        }
        Ok(any)
    }

    /// Starts `kind` again after `backoff`: cleans up what the dead one left, starts the new
    /// one where the run stands, waits until it has joined and connects everyone to it.
    fn restart(&mut self, kind: ProcessKind, backoff: Duration) -> Result<(), RunError> {
        // The configured back-off itself: the restart waits on purpose, for nothing but a stop
        // (then the run ends as stopped, without the restart).
        let until = Instant::now() + backoff;
        loop {
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            if wait_any(&[], Some(left))? == WaitOutcome::Stop {
                return Ok(());
            }
        }
        let cleaned = self.node.cleanup_dead_nodes();
        let count = {
            let c = self.restarts.entry(kind).or_default();
            *c += 1;
            *c
        };
        self.timing.restarted(kind);
        let restart = match kind {
            ProcessKind::Plant => Restart {
                resume: self.last_nav.map(|n| ResumePoint {
                    cycle: n.header.cycle,
                    position_m: n.position_m,
                    euler_rad: n.euler_rad,
                    velocity_body_mps: n.velocity_body_mps,
                    rates_body_radps: n.rates_body_radps,
                    rudder_rad: n.rudder_rad,
                    stern_rad: n.stern_rad,
                    propeller_radps: n.propeller_radps,
                }),
                log_path: None,
            },
            ProcessKind::Logger => {
                // What the dead logger wrote becomes a finished file first.
                let dead = self.log_paths[self.log_paths.len() - 1].clone();
                // A logger that could not start its file (a full disk) left none.
                if dead.exists() {
                    let text = match auv_logger::recover_in_place(
                        &dead,
                        &auv_logger::SinkOptions::default(),
                    ) {
                        Ok(r) => format!(
                            "recovered {}: {} messages spanning {:.2} s",
                            dead.display(),
                            r.messages,
                            r.span_s()
                        ),
                        Err(e) => format!("could not recover {}: {e}", dead.display()),
                    };
                    self.incident(event_kind::LOG_RECOVERED, kind, 0.0, text)?;
                }
                let first = &self.log_paths[0];
                let stem = first
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let next = first.with_file_name(format!("{stem}-{count}.mcap"));
                self.log_paths.push(next.clone());
                Restart {
                    resume: None,
                    log_path: Some(next),
                }
            }
            _ => Restart::default(),
        };
        // A lockstep run waits for the new process: held at the cycle it stands at, it loses
        // nothing to the restart (a restarted logger writes on from there).
        let hold = self.lockstep() && self.order.aborted == 0;
        // Nothing is read while the new process starts, so this is where the run stands after.
        let at = self.last_nav.map_or(0, |n| n.header.cycle);
        if hold {
            self.order.run_until_cycle = self.order.run_until_cycle.min(at);
            self.publish_order()?;
        }
        self.spawn(kind, &restart)?;
        match self.wait_for_join(self.options.startup_timeout) {
            Ok(()) => {}
            // A process that ends while the new one joins (the new one itself, when it cannot
            // start: a logger on a full disk) is one more death, for its response; a stop
            // (SIGTERM, SIGINT) while it joins ends the run as a stop at any other moment does:
            // the loop sees it next, and the newcomer is stopped with the others.
            // A newcomer that does not join in time (a machine too busy to start it) is
            // stopped: its death is one more, for its response, as if it had failed to start.
            Err(
                e @ (RunError::ChildExited { .. }
                | RunError::Interrupted
                | RunError::StartupTimeout(..)),
            ) => {
                if let RunError::StartupTimeout(timeout, missing) = e {
                    let text = format!(
                        "{} did not join within {timeout:?} of its restart (still waiting for {missing}): stopped",
                        kind.name()
                    );
                    self.incident(event_kind::PROCESS_HUNG, kind, timeout.as_secs_f64(), text)?;
                    if let Some(child) = self.children.iter_mut().find(|c| c.kind == kind) {
                        child.signal(libc::SIGKILL);
                        let _ = child.wait_for(Duration::from_secs(1));
                    }
                }
                if hold {
                    self.order.run_until_cycle = self.held_until();
                    self.publish_order()?;
                }
                return Ok(());
            }
            Err(e) => return Err(e),
        }
        self.order.reconnect_epoch += 1;
        if hold {
            // The logger connects to a new publisher (or, restarted itself, to every one) when
            // it next reads: the run goes one cycle on and waits until the logger has written
            // it. A restarted logger's count starts again.
            if kind == ProcessKind::Logger {
                self.answered.remove(&ProcessKind::Logger);
            }
            let after = self
                .answered
                .get(&ProcessKind::Logger)
                .copied()
                .unwrap_or(0)
                .max(at + 1);
            self.logger_hold = Some(self.logger_hold.map_or(after, |h| h.max(after)));
            self.order.run_until_cycle = self.held_until();
        }
        self.publish_order()?;
        self.expect_from = Instant::now();
        self.hung.retain(|(p, _)| *p != kind);
        let text = format!(
            "{} restarted ({count} of {}; {cleaned} dead node(s) cleaned up)",
            kind.name(),
            self.launch.responses.of(kind).max_restarts
        );
        self.incident(event_kind::PROCESS_RESTARTED, kind, f64::from(count), text)
    }

    /// Aborts the mission because of `cause`: the plant enters its safe state and ends the run.
    fn abort(&mut self, cause: ProcessKind) -> Result<(), RunError> {
        let text = format!("aborting the mission because of {}", cause.name());
        self.incident(event_kind::RUN_ABORTED, cause, 0.0, text)?;
        if !self.children.iter().any(|c| c.kind == ProcessKind::Plant) {
            // No plant to take the vehicle to its safe state: the run ends here.
            self.end = Some((self.last_header.cycle, end_reason::ABORTED));
        }
        self.order.aborted = 1;
        self.order.run_until_cycle = u64::MAX;
        self.publish_order()
    }

    /// Stops every child still running: SIGTERM (after SIGCONT for a stopped one), then SIGKILL
    /// after the grace time.
    fn stop_all(&mut self) {
        let grace = self.options.stop_grace;
        for child in self.children.iter_mut() {
            child.signal(libc::SIGCONT);
            child.signal(libc::SIGTERM);
        }
        for child in self.children.iter_mut() {
            child.stop(grace);
        }
    }
}

/// Deadline misses published one by one per process and second; the rest of the second's go
/// out in one event. Above 50 Hz a stage can miss more deadlines than this.
const MISS_EVENTS_PER_S: u32 = 50;

/// How often iceoryx2 is asked for the run's dead nodes.
const DEAD_NODE_CHECK: Duration = Duration::from_millis(500);
