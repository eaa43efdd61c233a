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

    pub(super) fn config_of(
        &self,
        process: ProcessKind,
        restart: &Restart,
    ) -> Result<String, RunError> {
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
            child.signal(libc::SIGCONT);
            child.signal(libc::SIGTERM);
        }
        for child in self.children.iter_mut() {
            child.stop(grace);
        }
    }
}
