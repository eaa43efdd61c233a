//! What the engine does to the run: planned faults injected, hung processes let go on, hangs
//! and deaths noticed and their responses (restart, degrade, abort) applied.

use super::*;

/// How long a restarted process that did not join is given to exit after SIGKILL; its death
/// is answered with the others'.
const NEWCOMER_GRACE: Duration = Duration::from_secs(1);

impl Engine {
    /// Waits for `process` to end after a kill, then answers every death.
    fn reap(&self, process: ProcessKind) -> Effect {
        Effect::Reap {
            process,
            within: self.stop_grace,
            answer: true,
        }
    }

    /// The planned fault whose time has come `now`, if one has: its incident and the signal
    /// that injects it (a kill is reaped, and the death answered, before the run goes on). The
    /// IO around then reports what came of it and calls [`Self::fault_settled`].
    pub fn due_fault(&mut self, running: &[ProcessKind], now: Instant) -> Option<Vec<Effect>> {
        let fault = self.faults.first().cloned()?;
        let due = decide::fault_due(
            &fault,
            self.lockstep,
            &self.answered,
            now.saturating_duration_since(self.started_at),
            self.period(),
        );
        if !due {
            return None;
        }
        self.faults.remove(0);
        let text = format!(
            "injected {:?} of {} at cycle {}",
            fault.kind,
            fault.process.name(),
            fault.cycle
        )
        .to_lowercase();
        let mut effects = vec![self.incident(
            event_kind::FAULT_INJECTED,
            fault.process,
            fault.cycle as f64,
            text,
        )];
        if running.contains(&fault.process) {
            match fault.kind {
                FaultKind::Kill => effects.push(Effect::Signal(fault.process, Signal::Kill)),
                FaultKind::Hang => {
                    effects.push(Effect::Signal(fault.process, Signal::Stop));
                    self.stopped.push((fault.process, now + fault.duration));
                }
                // The process injects these itself (its settings carry them).
                FaultKind::Slow | FaultKind::Corrupt | FaultKind::Drop => {}
            }
        }
        if fault.kind == FaultKind::Kill {
            // Deal with the death now, so a lockstep run goes on from a known state.
            effects.push(self.reap(fault.process));
        }
        Some(effects)
    }

    /// A fault has been injected and what it caused dealt with, `now`: a lockstep run goes on
    /// to the next fault's barrier, and nobody is expected to have answered before now.
    pub fn fault_settled(&mut self, now: Instant) -> Vec<Effect> {
        let mut effects = Vec::new();
        if self.lockstep {
            self.order.run_until_cycle = self.held_until();
            effects.push(self.order_effect());
        }
        self.expect_from = now;
        self.last_progress = now;
        effects
    }

    /// Lets processes stopped by an injected hang go on when their time is up.
    pub fn resume_hangs(&mut self, now: Instant) -> Vec<Effect> {
        let due: Vec<Effect> = self
            .stopped
            .iter()
            .filter(|(_, until)| *until <= now)
            .map(|(p, _)| Effect::Signal(*p, Signal::Continue))
            .collect();
        self.stopped.retain(|(_, until)| *until > now);
        if !due.is_empty() {
            self.last_progress = now;
        }
        due
    }

    /// Finds a process among the `running` that has not answered a cycle `hang_periods`
    /// control periods after the cycle's navigation state arrived, and answers with its
    /// response (empty when none is hung). A hung process to restart is killed and reaped, and
    /// restarted as a dead one.
    pub fn detect_hang(&mut self, running: &[ProcessKind], now: Instant) -> Vec<Effect> {
        let limit = self.hang_limit;
        let suspect = decide::hang_suspect(&decide::HangView {
            lockstep: self.lockstep,
            now,
            limit,
            expect_from: self.expect_from,
            running,
            answered: &self.answered,
            nav_arrival: &self.nav_arrival,
            hung: &self.hung,
        });
        let Some(process) = suspect else {
            return Vec::new();
        };
        self.hung.push((process, now));
        self.last_progress = now;
        let text = format!(
            "{} answered nothing for {} ms",
            process.name(),
            limit.as_millis()
        );
        let mut effects =
            vec![self.incident(event_kind::PROCESS_HUNG, process, limit.as_secs_f64(), text)];
        match self.action_of(process) {
            Action::Restart => {
                if running.contains(&process) {
                    effects.push(Effect::Signal(process, Signal::Kill));
                }
                self.stopped.retain(|(p, _)| *p != process);
                effects.push(self.reap(process));
            }
            Action::Degrade => {}
            Action::Abort => effects.extend(self.abort(process, running)),
        }
        effects
    }

    /// Whether it is time (`now`) to ask iceoryx2 for the run's dead nodes (every
    /// [`DEAD_NODE_CHECK`]): a process that is not a child of the supervisor (a tool attached
    /// to the run) is seen dying only this way.
    pub fn dead_node_check_due(&mut self, now: Instant) -> bool {
        if now.saturating_duration_since(self.dead_node_check) < DEAD_NODE_CHECK {
            return false;
        }
        self.dead_node_check = now;
        true
    }

    /// iceoryx2 reported the dead nodes `dead`, of which `cleaned` were cleaned up.
    pub fn dead_nodes(&mut self, dead: &[String], cleaned: usize, now: Instant) -> Vec<Effect> {
        if dead.is_empty() {
            return Vec::new();
        }
        self.last_progress = now;
        let text = format!(
            "iceoryx2 reports dead node(s) {}; {cleaned} cleaned up",
            dead.join(", ")
        );
        vec![self.incident(
            event_kind::PROCESS_EXITED,
            ProcessKind::Supervisor,
            cleaned as f64,
            text,
        )]
    }

    /// `process` died (`how`: its status, described); `running`: the children still running.
    pub fn exited(
        &mut self,
        process: ProcessKind,
        how: &str,
        running: &[ProcessKind],
        now: Instant,
    ) -> Vec<Effect> {
        self.last_progress = now;
        let text = format!("{} died ({how})", process.name());
        let mut effects = vec![self.incident(event_kind::PROCESS_EXITED, process, 0.0, text)];
        let response = self.responses.of(process);
        let used = self.restarts.get(&process).copied().unwrap_or(0);
        match decide::on_exit(&response, process, used) {
            ExitResponse::Restart { backoff } => effects.push(Effect::Restart { process, backoff }),
            ExitResponse::GoOnWithout { max_restarts } => {
                let text = format!(
                    "{} used up its {max_restarts} restarts: the run goes on without it{}",
                    process.name(),
                    if process == ProcessKind::Logger {
                        " (the log ends here)"
                    } else {
                        ""
                    }
                );
                effects.push(self.incident(event_kind::PROCESS_EXITED, process, 0.0, text));
            }
            ExitResponse::AbortRestartsUsedUp { max_restarts } => {
                let text = format!("{} used up its {max_restarts} restarts", process.name());
                effects.push(self.incident(event_kind::RUN_ABORTED, process, 0.0, text));
                effects.extend(self.abort(process, running));
            }
            ExitResponse::Degrade => {}
            ExitResponse::Abort => effects.extend(self.abort(process, running)),
        }
        effects
    }

    /// The back-off of a restart of `process` is over: what the new one starts with. A plant
    /// resumes where the run stands; a logger goes on in a new file, after the dead one's is
    /// finished ([`RestartPlan::recover`], then [`Self::log_recovered`]).
    pub fn restart_begins(&mut self, process: ProcessKind) -> RestartPlan {
        let count = {
            let c = self.restarts.entry(process).or_default();
            *c += 1;
            *c
        };
        self.timing.restarted(process);
        let (restart, recover) = match process {
            ProcessKind::Plant => (
                Restart {
                    resume: self.resume_point(),
                    log_path: None,
                },
                None,
            ),
            ProcessKind::Logger => {
                let dead = self.log_paths[self.log_paths.len() - 1].clone();
                let first = &self.log_paths[0];
                let stem = first
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let next = first.with_file_name(format!("{stem}-{count}.mcap"));
                self.log_paths.push(next.clone());
                (
                    Restart {
                        resume: None,
                        log_path: Some(next),
                    },
                    Some(dead),
                )
            }
            _ => (Restart::default(), None),
        };
        RestartPlan {
            count,
            restart,
            recover,
        }
    }

    /// What the dead logger wrote was finished into a file (`text` says how it went).
    pub fn log_recovered(&mut self, text: String) -> Effect {
        self.incident(event_kind::LOG_RECOVERED, ProcessKind::Logger, 0.0, text)
    }

    /// The new process is about to start. A lockstep run waits for it: held at the cycle it
    /// stands at, it loses nothing to the restart (a restarted logger writes on from there).
    pub fn restart_starts(&mut self) -> Vec<Effect> {
        if !self.holds_for_restart() {
            return Vec::new();
        }
        let at = self.current_cycle();
        self.order.run_until_cycle = self.order.run_until_cycle.min(at);
        vec![self.order_effect()]
    }

    fn holds_for_restart(&self) -> bool {
        self.lockstep && self.order.aborted == 0
    }

    /// The new `process` did not join (see [`Joined`]). One that timed out is stopped: its
    /// death is one more, for its response, as if it had failed to start. A lockstep run goes
    /// on as it was held before.
    pub fn restart_failed(
        &mut self,
        process: ProcessKind,
        joined: &Joined,
        now: Instant,
    ) -> Vec<Effect> {
        self.last_progress = now;
        let mut effects = Vec::new();
        if let Joined::TimedOut { timeout, missing } = joined {
            let text = format!(
                "{} did not join within {timeout:?} of its restart (still waiting for {missing}): stopped",
                process.name()
            );
            effects.push(self.incident(
                event_kind::PROCESS_HUNG,
                process,
                timeout.as_secs_f64(),
                text,
            ));
            effects.push(Effect::Signal(process, Signal::Kill));
            effects.push(Effect::Reap {
                process,
                within: NEWCOMER_GRACE,
                answer: false,
            });
        }
        if self.holds_for_restart() {
            self.order.run_until_cycle = self.held_until();
            effects.push(self.order_effect());
        }
        effects
    }

    /// The new `process` joined `now` (`cleaned`: the dead nodes cleaned up before it started):
    /// every publisher hands over to it (the reconnect epoch). In lockstep the logger connects
    /// to a new publisher (or, restarted itself, to every one) when it next reads: the run goes
    /// one cycle on and waits until the logger has written it. A restarted logger's count
    /// starts again.
    pub fn restart_joined(
        &mut self,
        process: ProcessKind,
        count: u32,
        cleaned: usize,
        now: Instant,
    ) -> Vec<Effect> {
        let at = self.current_cycle();
        self.order.reconnect_epoch += 1;
        if self.holds_for_restart() {
            if process == ProcessKind::Logger {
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
        let mut effects = vec![self.order_effect()];
        self.expect_from = now;
        self.last_progress = now;
        self.hung.retain(|(p, _)| *p != process);
        let text = format!(
            "{} restarted ({count} of {}; {cleaned} dead node(s) cleaned up)",
            process.name(),
            self.responses.of(process).max_restarts
        );
        effects.push(self.incident(
            event_kind::PROCESS_RESTARTED,
            process,
            f64::from(count),
            text,
        ));
        effects
    }

    /// Aborts the mission because of `cause`: the plant enters its safe state and ends the run
    /// (without a plant `running`, the run ends here).
    pub fn abort(&mut self, cause: ProcessKind, running: &[ProcessKind]) -> Vec<Effect> {
        let text = format!("aborting the mission because of {}", cause.name());
        let mut effects = vec![self.incident(event_kind::RUN_ABORTED, cause, 0.0, text)];
        if !running.contains(&ProcessKind::Plant) {
            self.end = Some((self.last_header.cycle, end_reason::ABORTED));
        }
        self.order.aborted = 1;
        self.order.run_until_cycle = u64::MAX;
        effects.push(self.order_effect());
        effects
    }
}
