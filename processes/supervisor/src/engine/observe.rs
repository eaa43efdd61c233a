//! What the engine makes of what the supervisor reads: samples gathered into cycles and closed
//! into the metrics, timing samples checked against their deadlines, refused samples and
//! dropped outputs reported when they start.

use super::*;

impl Engine {
    /// A sample of any topic the supervisor reads, arrived at `at`; the cycle's samples go to
    /// the metrics once the cycle closes.
    pub fn sample<T: Topic>(&mut self, sample: &T, at: Instant) {
        let cycle = sample.header().cycle;
        let any: &dyn std::any::Any = sample;
        if let Some(nav) = any.downcast_ref::<NavState>() {
            self.nav_arrival.entry(cycle).or_insert(at);
            self.misses
                .extend(self.timing.observe_nav(cycle, nav.header.publish_ns));
            if self.last_nav.is_none_or(|n| n.header.cycle <= cycle) {
                self.last_nav = Some(*nav);
            }
        }
        self.pending.entry(cycle).or_default().feed(sample);
    }

    /// A process's timing sample, arrived at `at`.
    pub fn timing(&mut self, t: &StageTiming, at: Instant) {
        self.got_timing = true;
        self.misses.extend(self.timing.observe_stage(t));
        if let Some(kind) = ProcessKind::from_u32(t.process) {
            let dropped = t.flags & ipc_types::timing_flags::OUTPUT_DROPPED != 0;
            self.drops.push((kind, t.header.cycle, dropped));
            let count = self.answered.entry(kind).or_default();
            *count = (*count).max(t.header.cycle + 1);
            self.last_report.insert(kind, at);
            if kind == ProcessKind::Plant && t.end_reason != end_reason::NONE {
                self.end = Some((t.header.cycle, t.end_reason));
            }
        }
    }

    /// Everything queued has been read (`now`, `now_ns` on the monotonic clock): deadline misses
    /// go out, the faults of the cycle reached are announced, refused samples (`rejected`: each
    /// topic read, its publisher and how many it refused so far) and dropped outputs reported,
    /// and the cycles complete (or given up on) go to the metrics. A cycle closed or a timing
    /// sample counts as the run moving (see [`Self::stalled`]).
    pub fn drained(
        &mut self,
        now: Instant,
        now_ns: u64,
        rejected: &[(&'static str, ProcessKind, u64)],
    ) -> Vec<Effect> {
        let mut events = self.miss_events.due(now_ns);
        for miss in std::mem::take(&mut self.misses) {
            events.extend(self.miss_events.admit(miss, now_ns));
        }
        let last_report = &self.last_report;
        self.hung
            .retain(|(p, at)| last_report.get(p).is_none_or(|t| t <= at));
        let mut effects: Vec<Effect> = self.misses_published(events).collect();
        self.report_faults(rejected, &mut effects);
        // Arrival times older than every process's next cycle are no longer needed.
        let oldest = ProcessKind::CHILDREN
            .iter()
            .map(|p| self.answered.get(p).copied().unwrap_or(0))
            .min()
            .unwrap_or(0);
        self.nav_arrival = self.nav_arrival.split_off(&oldest);
        let mut progressed = false;
        // A cycle goes to the metrics when its five samples are there, or, short of them (a
        // stage skipped it or was down), once the navigation state two cycles later is.
        let newest_nav = self.current_cycle();
        while let Some((&cycle, samples)) = self.pending.first_key_value() {
            let complete = samples.complete();
            let closed = newest_nav >= cycle + CYCLES_BEFORE_CLOSING;
            if !complete && !closed {
                break;
            }
            if let Some(samples) = self.pending.remove(&cycle) {
                self.close_cycle(&samples);
            }
            self.next_cycle = cycle + 1;
            progressed = true;
        }
        if progressed || std::mem::take(&mut self.got_timing) {
            self.last_progress = now;
        }
        effects
    }

    /// Hands a cycle's samples to the metrics.
    pub(super) fn close_cycle(&mut self, samples: &Cycle) {
        if self.metrics.observe_cycle(samples) {
            if let Some(nav) = samples.nav {
                self.last_header = nav.header;
            }
        }
    }

    /// Logs in-process faults as their cycle comes, refused samples and dropped outputs.
    fn report_faults(
        &mut self,
        rejected: &[(&'static str, ProcessKind, u64)],
        effects: &mut Vec<Effect>,
    ) {
        let current = self.current_cycle();
        while self.announced.first().is_some_and(|a| a.0 <= current) {
            let (cycle, process, text) = self.announced.remove(0);
            effects.push(self.incident(event_kind::FAULT_INJECTED, process, cycle as f64, text));
        }
        // The first refused sample of a topic is reported at once, later ones at most once a
        // second of simulation time, with their count.
        let every = (1.0 / self.period_s).ceil() as u64;
        for &(topic, publisher, count) in rejected {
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
                effects.push(self.incident(
                    event_kind::INVALID_OUTPUT,
                    publisher,
                    new as f64,
                    text,
                ));
            }
        }
        for (process, cycle, dropped) in std::mem::take(&mut self.drops) {
            let was = self.dropping.insert(process, dropped).unwrap_or(false);
            if dropped && !was {
                let text = format!("{} dropped its output from cycle {cycle}", process.name());
                effects.push(self.incident(
                    event_kind::OUTPUT_DROPPED,
                    process,
                    cycle as f64,
                    text,
                ));
            }
        }
    }

    pub(super) fn misses_published(
        &self,
        events: Vec<MissEvent>,
    ) -> impl Iterator<Item = Effect> + '_ {
        events.into_iter().map(|event| {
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
            Effect::Miss(self.event(cycle, event_kind::DEADLINE_MISS, process, seconds, &text))
        })
    }
}
