//! One run of a launch file: services, children, the monitoring loop and the orderly stop.

use crate::children::{describe, ChildProcess, Programs};
use crate::config::child_configs;
use crate::launch::LaunchFile;
use crate::metrics::{Metrics, MetricsSetup, Summary};
use crate::timing::{TimingReport, TimingSummary};
use auv_runtime::{
    cleanup_run, wait_any, Input, Node, Output, RunId, RuntimeError, Services, WaitOutcome,
    Wakeable,
};
use ipc_types::{
    end_reason, event_kind, run_command, FinCommand, Guidance, Header, NavState, ObstacleTracks,
    ObstacleTruth, ProcessKind, RunControl, StageTiming, SupervisorEvent,
};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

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
}

impl RunOptions {
    pub fn new(programs: Programs) -> RunOptions {
        RunOptions {
            programs,
            run_id: None,
            startup_timeout: Duration::from_secs(10),
            stall_timeout: Duration::from_secs(10),
            stop_grace: Duration::from_secs(5),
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
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub run_id: RunId,
    pub end: RunEnd,
    pub summary: Summary,
    pub log_path: PathBuf,
    /// Wall time from the start command to the end of the last cycle.
    pub wall_time: Duration,
    /// Cycles each child reported.
    pub cycles_per_process: BTreeMap<&'static str, u64>,
    /// Execution times, latencies and deadline misses.
    pub timing: TimingSummary,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("process binary {} not found (build it: cargo build --release --workspace)", .0.display())]
    MissingBinary(PathBuf),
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
    #[error("the logger did not finish the log ({0})")]
    LoggerFailed(String),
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

/// The samples of one cycle, gathered until all four are there.
#[derive(Default)]
struct CycleSamples {
    nav: Option<NavState>,
    truth: Option<ObstacleTruth>,
    guidance: Option<Guidance>,
    fin: Option<FinCommand>,
}

/// The supervisor's view of the topics.
struct Watch {
    nav: Input<NavState>,
    truth: Input<ObstacleTruth>,
    guidance: Input<Guidance>,
    fin: Input<FinCommand>,
    timing: Vec<Input<StageTiming>>,
}

/// Runs `launch` (read from `launch_path`, whose text is `launch_text`) to its end.
pub fn run(
    launch: &LaunchFile,
    launch_path: &std::path::Path,
    launch_text: &str,
    options: &RunOptions,
) -> Result<RunOutcome, RunError> {
    if let Some(missing) = options.programs.missing() {
        return Err(RunError::MissingBinary(missing));
    }
    auv_runtime::install_stop_handlers()
        .map_err(|e| RunError::Config(format!("signal handlers: {e}")))?;
    let run_id = options.run_id.clone().unwrap_or_else(RunId::generate);
    // Declared first so it is dropped last: after the children are gone and the node closed.
    let _files = RunFiles(run_id.clone());
    let log_path = launch
        .logger
        .dir
        .join(format!("{}-{}.mcap", launch.mission.name, run_id));
    let configs = child_configs(launch, &run_id, &log_path, launch_path, launch_text)
        .map_err(RunError::Config)?;

    let node = Node::new(ProcessKind::Supervisor, &run_id)?;
    let mut services = Services::default();
    node.create_topic::<NavState>(&mut services)?;
    node.create_topic::<ObstacleTruth>(&mut services)?;
    node.create_topic::<ObstacleTracks>(&mut services)?;
    node.create_topic::<Guidance>(&mut services)?;
    node.create_topic::<FinCommand>(&mut services)?;
    node.create_topic::<StageTiming>(&mut services)?;
    node.create_topic::<SupervisorEvent>(&mut services)?;
    node.create_topic::<RunControl>(&mut services)?;
    let control = node.publisher::<RunControl>()?;
    let events = node.publisher::<SupervisorEvent>()?;
    let watch = Watch {
        nav: node.subscriber()?,
        truth: node.subscriber()?,
        guidance: node.subscriber()?,
        fin: node.subscriber()?,
        timing: ProcessKind::CHILDREN
            .iter()
            .map(|p| node.subscriber_of::<StageTiming>(*p))
            .collect::<Result<_, _>>()?,
    };

    let mut children: Vec<ChildProcess> = Vec::new();
    for kind in ProcessKind::CHILDREN {
        let config = configs.get(&kind).map(String::as_str).unwrap_or_default();
        let child =
            ChildProcess::spawn(&options.programs, kind, &run_id, config).map_err(|reason| {
                RunError::Spawn {
                    process: kind.name(),
                    reason,
                }
            })?;
        tracing::debug!(process = kind.name(), pid = child.pid(), "started");
        children.push(child);
    }

    wait_for_start(&services, &mut children, options.startup_timeout)?;
    let start = Instant::now();
    events.publish(&SupervisorEvent::new(
        Header::new(0, 0.0),
        event_kind::RUN_STARTED,
        ProcessKind::Supervisor,
        0.0,
        &format!("run {run_id} started"),
    ))?;
    control.publish(&RunControl {
        header: Header::new(0, 0.0),
        command: run_command::START,
        ..RunControl::default()
    })?;

    let metrics = Metrics::new(MetricsSetup {
        waypoints_m: launch.planner.waypoints_m.clone(),
        fin_limit_rad: launch.plant.fin_limit_deg.to_radians(),
        vehicle_radius_m: launch.planner.vehicle_radius_m,
        period_s: launch.control_period_s(),
    });
    let timing = TimingReport::new(launch.deadlines.budgets(launch.control_period_s()));
    let mut monitor = Monitor {
        watch,
        events: &events,
        metrics,
        timing,
        pending: BTreeMap::new(),
        next_cycle: 0,
        last_header: Header::default(),
        end: None,
        answered: BTreeMap::new(),
    };
    let end = match monitor.follow(&mut children, options.stall_timeout) {
        Ok(end) => end,
        Err(e) => {
            stop_all(&mut children, options.stop_grace);
            return Err(e);
        }
    };
    let last = monitor.last_header;
    let wall_time = start.elapsed();
    let (kind, text) = match end {
        RunEnd::MissionComplete => (event_kind::MISSION_COMPLETE, "mission complete"),
        RunEnd::TimeLimit => (event_kind::TIME_LIMIT, "time limit reached"),
    };
    events.publish(&SupervisorEvent::new(
        last,
        kind,
        ProcessKind::Supervisor,
        0.0,
        text,
    ))?;

    // The logger first: every sample is published by now, and it drains its queues on SIGTERM.
    let logger = children
        .iter_mut()
        .find(|c| c.kind == ProcessKind::Logger)
        .map(|c| c.stop(options.stop_grace));
    stop_all(&mut children, options.stop_grace);
    match logger.flatten() {
        Some(status) if status.success() => {}
        other => {
            let why = children
                .iter_mut()
                .find(|c| c.kind == ProcessKind::Logger)
                .map_or_else(|| describe(other), |c| c.describe_end(other));
            return Err(RunError::LoggerFailed(why));
        }
    }
    Ok(RunOutcome {
        run_id,
        end,
        summary: monitor.metrics.summary(),
        log_path,
        wall_time,
        cycles_per_process: monitor.answered.clone(),
        timing: monitor.timing.summary(),
    })
}

/// Waits until every service has its publisher and subscribers, watching for children that die.
fn wait_for_start(
    services: &Services,
    children: &mut [ChildProcess],
    timeout: Duration,
) -> Result<(), RunError> {
    /// How often the service counts are read while the children start.
    const POLL: Duration = Duration::from_millis(2);
    let deadline = Instant::now() + timeout;
    loop {
        check_children(children)?;
        let missing = services.missing();
        if missing.is_empty() {
            return Ok(());
        }
        if Instant::now() >= deadline {
            return Err(RunError::StartupTimeout(timeout, missing.join(", ")));
        }
        let watches: Vec<&dyn Wakeable> = children.iter().map(|c| c as &dyn Wakeable).collect();
        if wait_any(&watches, Some(POLL))? == WaitOutcome::Stop {
            return Err(RunError::Interrupted);
        }
    }
}

fn check_children(children: &mut [ChildProcess]) -> Result<(), RunError> {
    for child in children.iter_mut() {
        if let Some(status) = child.exited() {
            return Err(RunError::ChildExited {
                process: child.kind.name(),
                status: child.describe_end(Some(status)),
            });
        }
    }
    Ok(())
}

/// The supervisor's state while a run goes on.
struct Monitor<'a> {
    watch: Watch,
    events: &'a Output<SupervisorEvent>,
    metrics: Metrics,
    timing: TimingReport,
    /// Samples of cycles not yet complete.
    pending: BTreeMap<u64, CycleSamples>,
    /// The next cycle to hand to the metrics.
    next_cycle: u64,
    last_header: Header,
    /// The plant's last cycle and why it ended there.
    end: Option<(u64, u32)>,
    /// Cycles each process has reported.
    answered: BTreeMap<&'static str, u64>,
}

impl Monitor<'_> {
    /// Follows the run until the plant reports its last cycle and every stage has answered it.
    fn follow(
        &mut self,
        children: &mut [ChildProcess],
        stall_timeout: Duration,
    ) -> Result<RunEnd, RunError> {
        /// Longest sleep between checks of the children.
        const TICK: Duration = Duration::from_millis(100);
        let mut last_progress = Instant::now();
        loop {
            if self.drain()? {
                last_progress = Instant::now();
            }
            if let Some(end) = self.finished() {
                return Ok(end);
            }
            check_children(children)?;
            if last_progress.elapsed() > stall_timeout {
                return Err(RunError::Stall(
                    stall_timeout,
                    self.next_cycle.saturating_sub(1),
                ));
            }
            let w = &self.watch;
            let mut wakeables: Vec<&dyn Wakeable> = vec![&w.nav, &w.truth, &w.guidance, &w.fin];
            wakeables.extend(w.timing.iter().map(|t| t as &dyn Wakeable));
            wakeables.extend(children.iter().map(|c| c as &dyn Wakeable));
            if wait_any(&wakeables, Some(TICK))? == WaitOutcome::Stop {
                return Err(RunError::Interrupted);
            }
        }
    }

    /// Reads everything queued; true when a cycle was completed.
    fn drain(&mut self) -> Result<bool, RunError> {
        let (pending, timing) = (&mut self.pending, &mut self.timing);
        let mut misses = Vec::new();
        self.watch.nav.receive_each(|s| {
            misses.extend(timing.observe_nav(s.header.cycle, s.header.publish_ns));
            pending.entry(s.header.cycle).or_default().nav = Some(*s);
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
        let (answered, end) = (&mut self.answered, &mut self.end);
        for input in &mut self.watch.timing {
            input.receive_each(|t| {
                misses.extend(timing.observe_stage(t));
                if let Some(kind) = ProcessKind::from_u32(t.process) {
                    let count = answered.entry(kind.name()).or_default();
                    *count = (*count).max(t.header.cycle + 1);
                    if kind == ProcessKind::Plant && t.end_reason != end_reason::NONE {
                        *end = Some((t.header.cycle, t.end_reason));
                    }
                }
            })?;
        }
        for miss in misses {
            self.events.publish(&SupervisorEvent::new(
                Header::new(miss.cycle, 0.0),
                event_kind::DEADLINE_MISS,
                miss.process,
                miss.took_ns as f64 / 1e9,
                &miss.to_string(),
            ))?;
        }
        let mut progressed = false;
        while let Some(CycleSamples {
            nav: Some(nav),
            truth: Some(truth),
            guidance: Some(guidance),
            fin: Some(fin),
        }) = self.pending.get(&self.next_cycle)
        {
            self.metrics.observe(nav, truth, guidance, fin);
            self.last_header = nav.header;
            self.pending.remove(&self.next_cycle);
            self.next_cycle += 1;
            progressed = true;
        }
        Ok(progressed)
    }

    /// How the run ended, once the plant has reported its last cycle and every stage answered it.
    fn finished(&self) -> Option<RunEnd> {
        let (last, reason) = self.end?;
        let stages_done = [
            ProcessKind::Sonar,
            ProcessKind::Planner,
            ProcessKind::Autopilot,
        ]
        .iter()
        .all(|p| self.answered.get(p.name()).is_some_and(|n| *n > last));
        (self.next_cycle > last && stages_done).then_some(
            if reason == end_reason::MISSION_COMPLETE {
                RunEnd::MissionComplete
            } else {
                RunEnd::TimeLimit
            },
        )
    }
}

/// Stops every child still running: SIGTERM, then SIGKILL after `grace`.
fn stop_all(children: &mut [ChildProcess], grace: Duration) {
    for child in children.iter_mut() {
        child.signal(libc::SIGTERM);
    }
    for child in children.iter_mut() {
        child.stop(grace);
    }
}
