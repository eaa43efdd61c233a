//! The run's life: the supervisor set up (services, children, start), a child's start and
//! configuration, the wait until everyone has joined, and the orderly stop (the logger first
//! to be stopped, the others after).

use super::*;

impl<'a> Supervisor<'a> {
    pub(super) fn new(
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
                poll_interval_s: auv_launch::child::observer_poll_interval_s(launch),
                ..Default::default()
            },
        )?;
        let mut services = Services::default();
        node.create_every_topic(&mut services)?;
        let control = node.publisher::<RunControl>()?;
        let events = node.publisher::<SupervisorEvent>()?;
        let mut open = OpenWatched {
            node: &node,
            watched: Vec::new(),
        };
        ipc_types::for_each_topic(&mut open)?;
        let watched = open.watched;
        let timing = ProcessKind::CHILDREN
            .iter()
            .map(|p| node.subscriber_of::<StageTiming>(*p))
            .collect::<Result<_, _>>()?;
        let first_log = launch
            .logger
            .dir
            .join(format!("{}-{}.mcap", launch.mission.name, run_id));
        let engine = Engine::new(
            launch,
            EngineOptions {
                stall_timeout: options.stall_timeout,
                stop_grace: options.stop_grace,
                first_log,
            },
            Instant::now(),
        );
        Ok(Supervisor {
            launch,
            launch_path,
            launch_text,
            options,
            machine,
            node,
            services,
            control,
            events,
            watched,
            timing,
            children: Vec::new(),
            engine,
            run_id,
        })
    }

    pub(super) fn config_of(
        &self,
        process: ProcessKind,
        restart: &Restart,
    ) -> Result<String, RunError> {
        let context = RunContext {
            launch: self.launch,
            run: self.run_id.as_str(),
            log_path: &self.engine.log_paths()[0],
            launch_path: self.launch_path,
            launch_text: self.launch_text,
            machine: &self.machine,
        };
        child_config(&context, process, restart).map_err(RunError::Config)
    }

    pub(super) fn spawn(&mut self, kind: ProcessKind, restart: &Restart) -> Result<(), RunError> {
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

    /// Stops the logger (SIGTERM, SIGKILL after `grace`) and reads on until it has gone: while
    /// it writes what it still had queued it publishes a timing sample per cycle, and in
    /// lockstep each of those would wait for room in our full buffers until it gave up. `None`
    /// without a logger; otherwise how it ended.
    pub(super) fn stop_logger(
        &mut self,
        grace: Duration,
    ) -> Result<Option<Result<(), String>>, RunError> {
        /// Longest sleep between two reads while the logger finishes.
        const POLL: Duration = Duration::from_millis(5);
        let Some(index) = self
            .children
            .iter()
            .position(|c| c.kind == ProcessKind::Logger)
        else {
            return Ok(None);
        };
        self.children[index].send_signal(rustix::process::Signal::TERM);
        let deadline = Instant::now() + grace;
        while !self.children[index].has_exited() {
            let now = Instant::now();
            if now >= deadline {
                // Out of time: no more waiting on the logger.
                break;
            }
            self.drain()?;
            let mut wakeables: Vec<&dyn Wakeable> = vec![&self.children[index]];
            wakeables.extend(self.timing.iter().map(|t| t as &dyn Wakeable));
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

    /// Waits until every service has its publisher and subscribers, watching for children that
    /// die.
    pub(super) fn wait_for_join(&mut self, timeout: Duration) -> Result<(), RunError> {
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

    /// Stops every child still running: SIGTERM (after SIGCONT for a stopped one), then SIGKILL
    /// after the grace time.
    pub(super) fn stop_all(&mut self) {
        let grace = self.options.stop_grace;
        for child in self.children.iter_mut() {
            child.send_signal(rustix::process::Signal::CONT);
            child.send_signal(rustix::process::Signal::TERM);
        }
        for child in self.children.iter_mut() {
            child.stop(grace);
        }
    }
}
