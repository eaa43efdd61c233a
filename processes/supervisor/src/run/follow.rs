//! Following a run: reading every topic, closing cycles into the metrics, reporting refused
//! samples, dropped outputs and deadline misses, and noticing the end.

use super::*;

impl<'a> Supervisor<'a> {
    /// Follows the run until the plant reports its last cycle and every stage has answered it.
    pub(super) fn follow(&mut self) -> Result<RunEnd, RunError> {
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
    pub(super) fn publish_misses(&mut self, events: Vec<MissEvent>) -> Result<(), RunError> {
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
    pub(super) fn drain(&mut self) -> Result<Drained, RunError> {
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
    pub(super) fn close_cycle(&mut self, samples: Cycle) {
        if self.metrics.observe_cycle(&samples) {
            if let Some(nav) = samples.nav {
                self.last_header = nav.header;
            }
        }
    }

    /// Logs in-process faults as their cycle comes, refused samples and dropped outputs.
    pub(super) fn report_faults(
        &mut self,
        drops: &[(ProcessKind, u64, bool)],
    ) -> Result<(), RunError> {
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
    pub(super) fn finished(&mut self) -> Option<RunEnd> {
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
}
