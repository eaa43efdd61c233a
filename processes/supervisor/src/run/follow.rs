//! Following a run: reading every topic into the engine, watching the children, and carrying
//! out the restarts the engine decides.

use super::*;

impl<'a> Supervisor<'a> {
    /// Follows the run until the plant reports its last cycle and every stage has answered it.
    pub(super) fn follow(&mut self) -> Result<RunEnd, RunError> {
        /// Longest sleep between checks of the children.
        const TICK: Duration = Duration::from_millis(20);
        // Lockstep runs go as fast as they can: show how far, in cycles of the time limit.
        let mut bar = self.lockstep().then(|| {
            let cycles = self.launch.mission.time_limit_s / self.launch.control_period_s();
            auv_console::progress::Progress::new(cycles.ceil() as u64, "lockstep run", "cycles")
        });
        loop {
            let backlog = self.drain()?;
            if let Some(bar) = &mut bar {
                bar.set(self.engine.next_cycle());
            }
            let effects = self.engine.release_logger(&self.running());
            self.apply(effects)?;
            if let Some(end) = self.engine.finished(Instant::now()) {
                return Ok(end);
            }
            let running = self.running();
            if let Some(effects) = self.engine.due_fault(&running, Instant::now()) {
                self.apply(effects)?;
                let effects = self.engine.fault_settled(Instant::now());
                self.apply(effects)?;
            }
            self.check_dead_nodes()?;
            // Deaths are answered first; hangs are looked at once none was left to answer, and
            // new ones once no stopped process was let go on.
            if !self.handle_exits()? {
                let effects = self.engine.resume_hangs(Instant::now());
                if !self.apply(effects)? {
                    let effects = self.engine.detect_hang(&self.running(), Instant::now());
                    self.apply(effects)?;
                }
            }
            if let Some((timeout, cycle)) = self.engine.stalled(Instant::now()) {
                return Err(RunError::Stall(timeout, cycle));
            }
            if observer_behind(backlog) && !stop_requested() {
                // Behind the loop: read on rather than sleep while it fills the buffers.
                continue;
            }
            let tick = TICK
                .min(self.engine.hang_limit())
                .min(self.node.settings().poll_interval().unwrap_or(TICK));
            let mut wakeables: Vec<&dyn Wakeable> =
                self.watched.iter().map(|w| w.wakeable()).collect();
            wakeables.extend(self.timing.iter().map(|t| t as &dyn Wakeable));
            wakeables.extend(self.children.iter().map(|c| c as &dyn Wakeable));
            if wait_any(&wakeables, Some(tick))? == WaitOutcome::Stop {
                // The run ends here, and like any other end.
                return Ok(RunEnd::Interrupted {
                    signal: auv_runtime::stop_signal(),
                });
            }
        }
    }

    /// Reads everything queued into the engine and carries out what it answers; the most
    /// samples one topic had queued (how far behind the loop the supervisor's poll is).
    pub(super) fn drain(&mut self) -> Result<usize, RunError> {
        let arrived = Instant::now();
        let mut backlog = 0;
        for watched in &mut self.watched {
            backlog = backlog.max(watched.drain(&mut self.engine, arrived)?);
        }
        let now = Instant::now();
        for input in &mut self.timing {
            let engine = &mut self.engine;
            input.receive_each(|t| engine.timing(t, now))?;
        }
        let refused: Vec<(&'static str, ProcessKind, u64)> =
            self.watched.iter().map(|w| w.refused()).collect();
        let effects = self
            .engine
            .drained(Instant::now(), auv_runtime::monotonic_ns(), &refused);
        self.apply(effects)?;
        Ok(backlog)
    }

    /// Asks iceoryx2 for dead nodes of the run when it is time: a process that is not a child
    /// of this supervisor (a tool attached to the run) is seen dying only this way. Its
    /// resources are cleaned up.
    fn check_dead_nodes(&mut self) -> Result<(), RunError> {
        if !self.engine.dead_node_check_due(Instant::now()) {
            return Ok(());
        }
        // A child's death is handled through its pidfd first; what is left is someone else's.
        if self.children.iter_mut().any(|c| c.has_exited()) {
            return Ok(());
        }
        let dead = self.node.dead_nodes();
        if dead.is_empty() {
            return Ok(());
        }
        let cleaned = self.node.cleanup_dead_nodes();
        let effects = self.engine.dead_nodes(&dead, cleaned, Instant::now());
        self.apply(effects)?;
        Ok(())
    }

    /// Tells the engine of every child that has exited and carries out its answer; true when
    /// one had.
    pub(super) fn handle_exits(&mut self) -> Result<bool, RunError> {
        let mut any = false;
        while let Some(index) = self.children.iter_mut().position(|c| c.has_exited()) {
            any = true;
            let mut child = self.children.remove(index);
            let kind = child.kind;
            let status = child.exited();
            let how = child.describe_end(status);
            drop(child);
            let effects = self
                .engine
                .exited(kind, &how, &self.running(), Instant::now());
            self.apply(effects)?;
        }
        Ok(any)
    }

    /// Starts `kind` again after `backoff`: cleans up what the dead one left, starts the new
    /// one where the run stands, waits until it has joined and tells the engine.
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
        let plan = self.engine.restart_begins(kind);
        // What the dead logger wrote becomes a finished file first; a logger that could not
        // start its file (a full disk) left none.
        if let Some(dead) = plan.recover.filter(|dead| dead.exists()) {
            let text =
                match auv_logger::recover_in_place(&dead, &auv_logger::SinkOptions::default()) {
                    Ok(r) => format!(
                        "recovered {}: {} messages spanning {:.2} s",
                        dead.display(),
                        r.messages,
                        r.span_s()
                    ),
                    Err(e) => format!("could not recover {}: {e}", dead.display()),
                };
            let effect = self.engine.log_recovered(text);
            self.apply(vec![effect])?;
        }
        let effects = self.engine.restart_starts();
        self.apply(effects)?;
        self.spawn(kind, &plan.restart)?;
        let joined = match self.wait_for_join(self.options.startup_timeout) {
            Ok(()) => Joined::Yes,
            // A process that ends while the new one joins (the new one itself, when it cannot
            // start: a logger on a full disk) is one more death, for its response; a stop
            // (SIGTERM, SIGINT) while it joins ends the run as a stop at any other moment does:
            // the loop sees it next, and the newcomer is stopped with the others.
            Err(RunError::ChildExited { .. } | RunError::Interrupted) => Joined::Ended,
            // A newcomer that does not join in time (a machine too busy to start it) is
            // stopped.
            Err(RunError::StartupTimeout(timeout, missing)) => {
                Joined::TimedOut { timeout, missing }
            }
            Err(e) => return Err(e),
        };
        if joined != Joined::Yes {
            let effects = self.engine.restart_failed(kind, &joined, Instant::now());
            self.apply(effects)?;
            return Ok(());
        }
        let effects = self
            .engine
            .restart_joined(kind, plan.count, cleaned, Instant::now());
        self.apply(effects)?;
        Ok(())
    }
}
