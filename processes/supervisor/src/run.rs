//! One run of a launch file, its IO: services, children, the monitoring loop that feeds the
//! [`Engine`] what it reads and carries out what the engine decides, and the orderly stop.

use crate::engine::{Effect, Engine, EngineOptions, Joined, Signal};
use crate::outcome::{Incident, RunEnd};
use auv_analysis::timing::TimingSummary;
use auv_analysis::Summary;
use auv_launch::child::{child_config, Restart, RunContext};
use auv_launch::{ClockMode, LaunchFile};
use auv_runtime::{
    cleanup_run, wait_any, wait_any_through_stop, Input, Node, Output, RunId, RuntimeError,
    Services, WaitOutcome, Wakeable,
};
use auv_runtime::{ChildProcess, Programs};
use ipc_types::{
    ProcessKind, Publisher, RunControl, StageTiming, SupervisorEvent, Topic, TopicVisitor,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod follow;
mod lifecycle;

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

/// A per-cycle topic the supervisor reads: every topic of `ipc_types::for_each_topic` with one
/// sample a cycle, a single publisher, and the supervisor among its readers.
trait Watched {
    /// Reads everything queued into `engine`; how many samples there were.
    fn drain(&mut self, engine: &mut Engine, at: Instant) -> Result<usize, RuntimeError>;
    /// The topic, its publisher and how many samples it refused so far.
    fn refused(&self) -> (&'static str, ProcessKind, u64);
    fn wakeable(&self) -> &dyn Wakeable;
}

/// A [`Watched`] topic and its one publisher.
struct Watch<T: Topic> {
    input: Input<T>,
    publisher: ProcessKind,
}

impl<T: Topic> Watched for Watch<T> {
    fn drain(&mut self, engine: &mut Engine, at: Instant) -> Result<usize, RuntimeError> {
        self.input.receive_each(|s| engine.sample(s, at))
    }
    fn refused(&self) -> (&'static str, ProcessKind, u64) {
        (T::NAME, self.publisher, self.input.rejected())
    }
    fn wakeable(&self) -> &dyn Wakeable {
        &self.input
    }
}

/// Opens the supervisor's [`Watched`] topics.
struct OpenWatched<'n> {
    node: &'n Node,
    watched: Vec<Box<dyn Watched>>,
}

impl TopicVisitor for OpenWatched<'_> {
    type Error = RuntimeError;
    fn visit<T: Topic>(&mut self) -> Result<(), RuntimeError> {
        if let Publisher::One(publisher) = T::PUBLISHER {
            if T::ONE_PER_CYCLE && T::SUBSCRIBERS.contains(&ProcessKind::Supervisor) {
                self.watched.push(Box::new(Watch::<T> {
                    input: self.node.subscriber()?,
                    publisher,
                }));
            }
        }
        Ok(())
    }
}

/// The IO of a run: the topics, the children and the engine that decides what to do with them.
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
    events: Output<SupervisorEvent>,
    /// The per-cycle topics, the control loop's first first.
    watched: Vec<Box<dyn Watched>>,
    timing: Vec<Input<StageTiming>>,
    children: Vec<ChildProcess>,
    engine: Engine,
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

    /// The children running.
    fn running(&self) -> Vec<ProcessKind> {
        self.children.iter().map(|c| c.kind).collect()
    }

    fn child(&mut self, kind: ProcessKind) -> Option<&mut ChildProcess> {
        self.children.iter_mut().find(|c| c.kind == kind)
    }

    /// Carries out what the engine asked, in order; true when there was anything to do.
    fn apply(&mut self, effects: Vec<Effect>) -> Result<bool, RunError> {
        let any = !effects.is_empty();
        for effect in effects {
            match effect {
                Effect::Order(order) => self.control.publish(&order)?,
                Effect::Incident(event) => {
                    tracing::info!(
                        process =
                            ProcessKind::from_u32(event.process).map_or("?", ProcessKind::name),
                        cycle = event.header.cycle,
                        "{}",
                        event.text()
                    );
                    self.events.publish(&event)?;
                }
                Effect::Miss(event) => self.events.publish(&event)?,
                Effect::Signal(kind, signal) => {
                    let signal = match signal {
                        Signal::Kill => rustix::process::Signal::KILL,
                        Signal::Stop => rustix::process::Signal::STOP,
                        Signal::Continue => rustix::process::Signal::CONT,
                    };
                    if let Some(child) = self.child(kind) {
                        child.send_signal(signal);
                    }
                }
                Effect::Reap {
                    process,
                    within,
                    answer,
                } => {
                    if let Some(child) = self.child(process) {
                        child.wait_for(within);
                    }
                    if answer {
                        self.handle_exits()?;
                    }
                }
                Effect::Restart { process, backoff } => self.restart(process, backoff)?,
            }
        }
        Ok(any)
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
        let started_at = Instant::now();
        let effects = self.engine.started(&self.run_id.to_string(), started_at);
        self.apply(effects)?;
        let end = self.follow()?;
        let wall_time = started_at.elapsed();
        let effects = self.engine.ended(end);
        self.apply(effects)?;
        // The logger first: every sample is published by now, and it drains its queues on
        // SIGTERM.
        let logger = self.stop_logger(self.options.logger_grace)?;
        self.stop_all();
        // A logger that could not finish its file (a full disk at the end) leaves the run's
        // outcome as it was: the summary still goes out, and the exit code says the log is
        // incomplete.
        if let Some(Err(why)) = &logger {
            let effect = self.engine.log_unfinished(why);
            self.apply(vec![effect])?;
        }
        let (summary, cycles_per_process, timing, incidents) = self.engine.results();
        Ok(RunOutcome {
            run_id: self.run_id.clone(),
            end,
            summary,
            log_paths: self.engine.log_paths().to_vec(),
            wall_time,
            cycles_per_process,
            timing,
            incidents,
            log_complete: matches!(logger, Some(Ok(()))),
        })
    }
}
