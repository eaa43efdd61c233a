//! What the supervisor does to the run: injecting planned faults, letting hung processes go
//! on, noticing hangs and deaths and applying their responses (restart, degrade, abort).

use super::*;

impl<'a> Supervisor<'a> {
    /// Injects the faults whose time has come; true when one was.
    pub(super) fn inject_due_faults(&mut self) -> Result<bool, RunError> {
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
    pub(super) fn resume_hangs(&mut self) -> Result<bool, RunError> {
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
    pub(super) fn detect_hangs(&mut self) -> Result<bool, RunError> {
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
    pub(super) fn check_dead_nodes(&mut self) -> Result<bool, RunError> {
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
    pub(super) fn handle_exits(&mut self) -> Result<bool, RunError> {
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
    pub(super) fn restart(&mut self, kind: ProcessKind, backoff: Duration) -> Result<(), RunError> {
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
    pub(super) fn abort(&mut self, cause: ProcessKind) -> Result<(), RunError> {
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
}
