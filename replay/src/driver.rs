//! The replay itself: one fresh process fed the recorded inputs through the runtime.

use crate::{apply_settings, compare_cycle, Recording, ReplayError, ReplayReport};
use auv_launch::child::{child_config, Restart, RunContext};
use auv_launch::LaunchFile;
use auv_runtime::{wait_any, Input, Node, RunId, Services, WaitOutcome, Wakeable};
use auv_runtime::{ChildProcess, Programs};
use ipc_types::{
    FinCommand, Guidance, NavState, ObstacleTracks, ObstacleTruth, ProcessKind, RunControl,
    StageTiming, Topic,
};
use serde::de::DeserializeOwned;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The processes that can be replayed: the stages, each driven by the navigation state and its
/// upstream stage's output.
pub const REPLAYABLE: [ProcessKind; 3] = [
    ProcessKind::Sonar,
    ProcessKind::Planner,
    ProcessKind::Autopilot,
];

/// What to replay and how.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    /// The recorded log.
    pub log: PathBuf,
    /// The process to replay, one of [`REPLAYABLE`].
    pub process: ProcessKind,
    /// A launch file to configure the process from instead of the one the log holds.
    pub launch: Option<PathBuf>,
    /// Settings changed on top (`section.key=value`, see [`apply_settings`]).
    pub set: Vec<String>,
    /// Where the process's executable is.
    pub programs: Programs,
    /// How long the process may take to join.
    pub startup_timeout: Duration,
    /// How long the process may take to answer one cycle (a held input takes the launch
    /// file's input timeout).
    pub cycle_timeout: Duration,
    /// How long the process may take to end when told to.
    pub stop_grace: Duration,
}

impl ReplayOptions {
    /// Replays `process` of `log` with the executables of `programs` and default timeouts.
    pub fn new(log: PathBuf, process: ProcessKind, programs: Programs) -> ReplayOptions {
        ReplayOptions {
            log,
            process,
            launch: None,
            set: Vec::new(),
            programs,
            startup_timeout: Duration::from_secs(30),
            cycle_timeout: Duration::from_secs(10),
            stop_grace: Duration::from_secs(5),
        }
    }
}

/// Removes the replay's iceoryx2 files when dropped: after the process and the nodes are gone.
struct RunFiles(RunId);

impl Drop for RunFiles {
    fn drop(&mut self) {
        if let Err(e) = auv_runtime::cleanup_run(&self.0) {
            tracing::warn!(run = %self.0, "cleaning up the replay's files: {e}");
        }
    }
}

/// Replays `options.process` against the log and reports the first divergence or the match.
pub fn replay(options: &ReplayOptions) -> Result<ReplayReport, ReplayError> {
    let process = options.process;
    if !REPLAYABLE.contains(&process) {
        return Err(ReplayError::NotReplayable(process.name().to_string()));
    }
    let (upstream, output, producer) = match process {
        ProcessKind::Sonar => (
            ObstacleTruth::NAME,
            ObstacleTracks::NAME,
            ProcessKind::Plant,
        ),
        ProcessKind::Planner => (ObstacleTracks::NAME, Guidance::NAME, ProcessKind::Sonar),
        _ => (Guidance::NAME, FinCommand::NAME, ProcessKind::Planner),
    };
    let producer_timing = StageTiming::service_name(producer);
    let recording = Recording::open(
        &options.log,
        &[NavState::NAME, upstream, output, &producer_timing],
    )?;
    let (launch_path, text) = match &options.launch {
        Some(path) => (
            path.clone(),
            auv_launch::read_launch_text(path)
                .map_err(|e| ReplayError::Launch(format!("{}: {e}", path.display())))?,
        ),
        None => (recording.launch_file.clone(), recording.launch_text.clone()),
    };
    let text = apply_settings(&text, &options.set)?;
    let launch =
        LaunchFile::parse(&launch_path, &text).map_err(|e| ReplayError::Launch(e.to_string()))?;
    auv_runtime::install_stop_handlers().map_err(|e| ReplayError::Launch(e.to_string()))?;
    // A run id like any run's: iceoryx2's socket paths have no room for a longer one.
    let run = RunId::generate();
    // Declared before everything that uses the run, so it is dropped last.
    let _files = RunFiles(run.clone());
    auv_runtime::claim_run(&run)?;
    let machine = auv_launch::Machine::this();
    let context = RunContext {
        launch: &launch,
        run: run.as_str(),
        // Only the logger writes a log; a replay starts no logger.
        log_path: std::path::Path::new(""),
        launch_path: &launch_path,
        launch_text: &text,
        machine: &machine,
    };
    let config =
        child_config(&context, process, &Restart::default()).map_err(ReplayError::Launch)?;
    let stage = Stage {
        recording: &recording,
        run: &run,
        config: &config,
        options,
    };
    match process {
        ProcessKind::Sonar => stage.drive::<ObstacleTruth, ObstacleTracks>(producer),
        ProcessKind::Planner => stage.drive::<ObstacleTracks, Guidance>(producer),
        _ => stage.drive::<Guidance, FinCommand>(producer),
    }
}

/// One stage being replayed.
struct Stage<'a> {
    recording: &'a Recording,
    run: &'a RunId,
    config: &'a str,
    options: &'a ReplayOptions,
}

impl Stage<'_> {
    /// Replays a stage that turns the navigation state and `B` (published by `producer`) into
    /// `O`.
    fn drive<B: Topic + DeserializeOwned, O: Topic>(
        &self,
        producer: ProcessKind,
    ) -> Result<ReplayReport, ReplayError> {
        let process = self.options.process;
        let navs = self.recording.first_by_cycle::<NavState>(NavState::NAME)?;
        if navs.is_empty() {
            return Err(ReplayError::NothingRecorded(NavState::NAME.to_string()));
        }
        let upstream = self.recording.first_by_cycle::<B>(B::NAME)?;
        let producer_timing = self
            .recording
            .first_by_cycle::<StageTiming>(&StageTiming::service_name(producer))?;
        let expected = self.recording.by_cycle(O::NAME)?;

        // The supervisor's part (the services and the run's orders) and the upstream
        // publishers'.
        let node = Node::new(ProcessKind::Supervisor, self.run)?;
        let mut services = Services::default();
        node.create_topic::<NavState>(&mut services)?;
        node.create_topic::<B>(&mut services)?;
        node.create_topic::<O>(&mut services)?;
        node.create_topic::<StageTiming>(&mut services)?;
        node.create_topic::<RunControl>(&mut services)?;
        let control = node.publisher::<RunControl>()?;
        let nav_out = node.publisher::<NavState>()?;
        let upstream_out = node.publisher::<B>()?;
        let producer_node = Node::new(producer, self.run)?;
        let producer_timing_out = producer_node.publisher::<StageTiming>()?;
        let mut outputs = node.subscriber::<O>()?;
        let mut timing = node.subscriber_of::<StageTiming>(process)?;

        let mut child = ChildProcess::spawn(&self.options.programs, process, self.run, self.config)
            .map_err(|reason| ReplayError::Spawn {
                process: process.name().to_string(),
                reason,
            })?;
        let result = (|| {
            self.wait_joined(&services, &mut child)?;
            control.publish(&RunControl {
                started: 1,
                run_until_cycle: u64::MAX,
                ..RunControl::default()
            })?;
            let mut report = ReplayReport {
                process,
                run_id: self.run.to_string(),
                cycles: 0,
                samples_matched: 0,
                divergence: None,
            };
            for (cycle, nav) in &navs {
                if let Some(t) = producer_timing.get(cycle) {
                    producer_timing_out.publish(t)?;
                }
                if let Some(b) = upstream.get(cycle) {
                    upstream_out.publish(b)?;
                }
                // The cycle's clock last: the stage computes as soon as it sees it.
                nav_out.publish(nav)?;
                report.cycles += 1;
                let replayed = self.answer(&mut outputs, &mut timing, &mut child, *cycle)?;
                let recorded = expected.get(cycle).map_or(&[][..], Vec::as_slice);
                match compare_cycle(O::NAME, *cycle, recorded, &replayed) {
                    Ok(n) => report.samples_matched += n,
                    Err(divergence) => {
                        report.divergence = Some(divergence);
                        break;
                    }
                }
            }
            Ok(report)
        })();
        child.stop(self.options.stop_grace);
        result
    }

    /// Waits until the process has opened its last port (its timing publisher).
    fn wait_joined(
        &self,
        services: &Services,
        child: &mut ChildProcess,
    ) -> Result<(), ReplayError> {
        /// How often the service counts are read while the process starts.
        const POLL: Duration = Duration::from_millis(2);
        let process = self.options.process;
        let timing = StageTiming::service_name(process);
        let deadline = Instant::now() + self.options.startup_timeout;
        loop {
            if child.has_exited() {
                let status = child.exited();
                return Err(ReplayError::ChildEnded {
                    process: process.name().to_string(),
                    cycle: 0,
                    how: child.describe_end(status),
                });
            }
            if services
                .joined(&timing)
                .is_some_and(|(publishers, _)| publishers >= 1)
            {
                return Ok(());
            }
            if Instant::now() >= deadline {
                return Err(ReplayError::NoAnswer {
                    process: process.name().to_string(),
                    cycle: 0,
                    seconds: self.options.startup_timeout.as_secs_f64(),
                });
            }
            if wait_any(&[&*child], Some(POLL))? == WaitOutcome::Stop {
                return Err(ReplayError::Interrupted);
            }
        }
    }

    /// The outputs of `cycle` (as JSON), once the process's timing sample says it is done.
    fn answer<O: Topic>(
        &self,
        outputs: &mut Input<O>,
        timing: &mut Input<StageTiming>,
        child: &mut ChildProcess,
        cycle: u64,
    ) -> Result<Vec<serde_json::Value>, ReplayError> {
        let process = self.options.process.name().to_string();
        let deadline = Instant::now() + self.options.cycle_timeout;
        let mut replayed = Vec::new();
        loop {
            // Timing first: a stage publishes its output before its timing sample, so once the
            // timing of the cycle is in, so is the output. A stage publishes one output per
            // cycle, and its timing sample wakes no one unless the output was dropped: the
            // cycle's output is an answer as well.
            let mut done = false;
            timing.receive_each(|t| done |= t.header.cycle >= cycle)?;
            let mut encoded = Ok(());
            outputs.receive_each(|o| {
                if o.header().cycle == cycle {
                    done = true;
                    match serde_json::to_value(o) {
                        Ok(v) => replayed.push(v),
                        Err(e) => encoded = Err(e),
                    }
                }
            })?;
            encoded.map_err(|e| ReplayError::BadSample {
                topic: O::NAME.to_string(),
                index: replayed.len(),
                reason: e.to_string(),
            })?;
            if done {
                return Ok(replayed);
            }
            if child.has_exited() {
                let status = child.exited();
                return Err(ReplayError::ChildEnded {
                    process,
                    cycle,
                    how: child.describe_end(status),
                });
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(ReplayError::NoAnswer {
                    process,
                    cycle,
                    seconds: self.options.cycle_timeout.as_secs_f64(),
                });
            }
            let wakeables: [&dyn Wakeable; 3] = [&*outputs, &*timing, &*child];
            if wait_any(&wakeables, Some(deadline - now))? == WaitOutcome::Stop {
                return Err(ReplayError::Interrupted);
            }
        }
    }
}
