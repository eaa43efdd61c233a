//! Following a run: reading every topic into the engine, watching the children, and carrying
//! out the restarts the engine decides.

use super::*;
use auv_runtime::{run_observer, Observer, ObserverPass};
use std::ops::ControlFlow;

/// Longest sleep between checks of the children.
const TICK: Duration = Duration::from_millis(20);

/// The supervisor as an observer of its run ([`auv_runtime::run_observer`] does the loop): a
/// pass reads every topic into the engine, watches the children and carries out what the
/// engine answers; the children's pidfds wake it.
struct Following<'s, 'a> {
    supervisor: &'s mut Supervisor<'a>,
    /// Lockstep runs go as fast as they can: how far, in cycles of the time limit.
    bar: Option<auv_console::progress::Progress>,
}

impl Observer for Following<'_, '_> {
    type Error = RunError;
    type End = RunEnd;
    /// A stop ends the run where it stands, like any other end.
    const DRAIN_ON_STOP: bool = false;

    fn pass(&mut self, _now_ns: u64) -> Result<ControlFlow<RunEnd, ObserverPass>, RunError> {
        let this = &mut *self.supervisor;
        let read = this.drain()?;
        if let Some(bar) = &mut self.bar {
            bar.set(this.engine.next_cycle());
        }
        let effects = this.engine.release_logger(&this.running());
        this.apply(effects)?;
        if let Some(end) = this.engine.finished(Instant::now()) {
            return Ok(ControlFlow::Break(end));
        }
        let running = this.running();
        if let Some(effects) = this.engine.due_fault(&running, Instant::now()) {
            this.apply(effects)?;
            let effects = this.engine.fault_settled(Instant::now());
            this.apply(effects)?;
        }
        this.check_dead_nodes()?;
        // Deaths are answered first; hangs are looked at once none was left to answer, and
        // new ones once no stopped process was let go on.
        if !this.handle_exits()? {
            let effects = this.engine.resume_hangs(Instant::now());
            if !this.apply(effects)? {
                let effects = this.engine.detect_hang(&this.running(), Instant::now());
                this.apply(effects)?;
            }
        }
        if let Some((timeout, cycle)) = this.engine.stalled(Instant::now()) {
            return Err(RunError::Stall(timeout, cycle));
        }
        Ok(ControlFlow::Continue(read))
    }

    fn sleep_limit(&self, _now_ns: u64) -> Duration {
        TICK.min(self.supervisor.engine.hang_limit())
    }

    fn wakeables(&self) -> Vec<&dyn Wakeable> {
        let this = &*self.supervisor;
        let mut wakeables: Vec<&dyn Wakeable> = this.watched.iter().map(|w| w.wakeable()).collect();
        wakeables.extend(this.timing.iter().map(|t| t as &dyn Wakeable));
        wakeables.extend(this.children.iter().map(|c| c as &dyn Wakeable));
        wakeables
    }
}

impl<'a> Supervisor<'a> {
    /// Follows the run until the plant reports its last cycle and every stage has answered it,
    /// or a stop ends it.
    pub(super) fn follow(&mut self) -> Result<RunEnd, RunError> {
        let bar = self.lockstep().then(|| {
            let cycles = self.launch.mission.time_limit_s / self.launch.control_period_s();
            auv_console::progress::Progress::new(cycles.ceil() as u64, "lockstep run", "cycles")
        });
        let poll = self.node.settings().poll_interval();
        let mut following = Following {
            supervisor: self,
            bar,
        };
        match run_observer(poll, &mut following)? {
            Some(end) => Ok(end),
            None => Ok(RunEnd::Interrupted {
                signal: auv_runtime::stop_signal(),
            }),
        }
    }

    /// Reads everything queued into the engine and carries out what it answers; what it read:
    /// every sample, and as cycles the most samples one per-cycle topic had queued (how far
    /// behind the loop the supervisor's poll is).
    pub(super) fn drain(&mut self) -> Result<ObserverPass, RunError> {
        let arrived = Instant::now();
        let mut read = ObserverPass::default();
        for watched in &mut self.watched {
            let samples = watched.drain(&mut self.engine, arrived)?;
            read.samples += samples;
            read.cycles = read.cycles.max(samples);
        }
        let now = Instant::now();
        for input in &mut self.timing {
            let engine = &mut self.engine;
            read.samples += input.receive_each(|t| engine.timing(t, now))?;
        }
        let refused: Vec<(&'static str, ProcessKind, u64)> =
            self.watched.iter().map(|w| w.refused()).collect();
        let effects = self
            .engine
            .drained(Instant::now(), auv_runtime::monotonic_ns(), &refused);
        self.apply(effects)?;
        Ok(read)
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
