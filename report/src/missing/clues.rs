//! The clues a log gives of why cycles are missing (the stage timings' skips and drops, refused
//! samples, the supervisor's events), gathered once per run and asked per gap.

use super::{
    CycleTopic, Evidence, GapReason, Lifecycle, MissingRange, EVENT_REACH_S, INVALID_REPORT_S,
};
use crate::read::RunLog;
use ipc_types::{event_kind, timing_flags, ProcessKind, SupervisorEvent};
use std::collections::{BTreeMap, BTreeSet};

/// Inclusive cycle ranges, possibly overlapping, to ask whether they hold a cycle.
#[derive(Debug, Default)]
struct Spans(Vec<(u64, u64)>);

impl Spans {
    fn add(&mut self, first: u64, last: u64) {
        if first <= last {
            self.0.push((first, last));
        }
    }

    /// Sorts and merges them (before [`Spans::holds`]).
    fn merged(mut self) -> Spans {
        self.0.sort_unstable();
        let mut out: Vec<(u64, u64)> = Vec::with_capacity(self.0.len());
        for (a, b) in self.0 {
            match out.last_mut() {
                Some(prev) if a <= prev.1.saturating_add(1) => prev.1 = prev.1.max(b),
                _ => out.push((a, b)),
            }
        }
        Spans(out)
    }

    fn holds(&self, cycle: u64) -> bool {
        let i = self.0.partition_point(|(a, _)| *a <= cycle);
        i > 0 && self.0[i - 1].1 >= cycle
    }
}

/// Spans of one kind of evidence, per process, from timing samples and from events.
#[derive(Debug, Default)]
struct PerProcess {
    timing: BTreeMap<ProcessKind, Spans>,
    events: BTreeMap<ProcessKind, Spans>,
}

impl PerProcess {
    fn merged(self) -> PerProcess {
        let merge = |m: BTreeMap<ProcessKind, Spans>| {
            m.into_iter()
                .map(|(p, s)| (p, s.merged()))
                .collect::<BTreeMap<_, _>>()
        };
        PerProcess {
            timing: merge(self.timing),
            events: merge(self.events),
        }
    }

    /// What says `process` did this to `cycle`, if anything.
    fn at(&self, process: ProcessKind, cycle: u64) -> Option<Evidence> {
        let mut found = Evidence::default();
        if self.timing.get(&process).is_some_and(|s| s.holds(cycle)) {
            found = found.or(Evidence::TIMING);
        }
        if self.events.get(&process).is_some_and(|s| s.holds(cycle)) {
            found = found.or(Evidence::EVENTS);
        }
        (found != Evidence::default()).then_some(found)
    }
}

/// A reason found for a single cycle, before cycles are joined into ranges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Found {
    Refused,
    Dropped(ProcessKind),
    Skipped(ProcessKind),
    NotReceived,
}

/// What single-cycle evidence says of a cycle, and which records say it.
type Finding = Option<(Found, Evidence)>;

/// A lifecycle event's reach: the cycles it may concern.
#[derive(Debug)]
struct Window {
    process: ProcessKind,
    what: Lifecycle,
    first: u64,
    last: u64,
}

/// Everything in the log that may explain a missing cycle.
#[derive(Debug)]
pub(super) struct Clues {
    refused: BTreeMap<CycleTopic, BTreeSet<u64>>,
    dropped: PerProcess,
    skipped: PerProcess,
    windows: Vec<Window>,
    /// Per topic, the cycles its publisher's invalid samples may be of, as inclusive ranges.
    invalid: Vec<(CycleTopic, u64, u64)>,
    /// The cycles of the supervisor's events of the run's end.
    ends: Vec<u64>,
    /// [`EVENT_REACH_S`] in cycles.
    reach: u64,
}

/// The stages that go past cycles when late; the plant never does, and the logger's misses
/// beyond the rate of single events may be slow writes.
const SKIPPING_STAGES: [ProcessKind; 3] = [
    ProcessKind::Sonar,
    ProcessKind::Planner,
    ProcessKind::Autopilot,
];

/// The kinds of the supervisor's events of a run's end.
const END_KINDS: [u32; 5] = [
    event_kind::MISSION_COMPLETE,
    event_kind::TIME_LIMIT,
    event_kind::RUN_ABORTED,
    event_kind::WAYPOINT_MISSED,
    event_kind::RUN_INTERRUPTED,
];

impl Clues {
    pub(super) fn of(run: &RunLog) -> Clues {
        let period_s = run.setup.control_period_s();
        // Whole cycles covering `s` seconds (a non-finite or negative span covers none).
        let cycles_in = |s: f64| (s / period_s).ceil() as u64;
        let reach = cycles_in(EVENT_REACH_S).max(1);
        let refused = CycleTopic::ALL
            .iter()
            .filter_map(|t| Some((*t, run.refused_cycles.get(t.name())?.clone())))
            .collect();
        let mut dropped = PerProcess::default();
        let mut skipped = PerProcess::default();
        for t in &run.timings {
            let Some(process) = ProcessKind::from_u32(t.process) else {
                continue;
            };
            let cycle = t.header.cycle;
            if t.flags & timing_flags::OUTPUT_DROPPED != 0 {
                dropped.timing.entry(process).or_default().add(cycle, cycle);
            }
            // The cycles it went past come just before the one it reports.
            let n = u64::from(t.skipped);
            if n > 0 && cycle > 0 {
                skipped
                    .timing
                    .entry(process)
                    .or_default()
                    .add(cycle.saturating_sub(n), cycle - 1);
            }
        }
        let mut windows = Vec::new();
        let mut invalid = Vec::new();
        let mut ends = Vec::new();
        for e in &run.events {
            let Some(process) = ProcessKind::from_u32(e.process) else {
                continue;
            };
            let cycle = e.header.cycle;
            match e.kind {
                event_kind::OUTPUT_DROPPED => {
                    // `value` is the cycle from which the process dropped its output; its
                    // timing samples say how long it went on.
                    let from = e.value as u64;
                    dropped.events.entry(process).or_default().add(from, from);
                }
                event_kind::DEADLINE_MISS => {
                    if let Some(last) = skip_last(e, SKIPPING_STAGES.contains(&process)) {
                        skipped.events.entry(process).or_default().add(cycle, last);
                    }
                }
                event_kind::INVALID_OUTPUT => {
                    // The topic is named by the text alone ("<process> published N invalid
                    // sample(s) on <topic>"): the plant publishes more than one per-cycle topic.
                    let text = e.text();
                    let before = reach.saturating_add(cycles_in(INVALID_REPORT_S));
                    for topic in CycleTopic::ALL {
                        if topic.publisher() == process
                            && text.contains(&format!(" on {}", topic.name()))
                        {
                            invalid.push((
                                topic,
                                cycle.saturating_sub(before),
                                cycle.saturating_add(reach),
                            ));
                        }
                    }
                }
                kind if END_KINDS.contains(&kind) => ends.push(cycle),
                kind => {
                    let Some(what) = Lifecycle::of(kind) else {
                        continue;
                    };
                    if process == ProcessKind::Supervisor {
                        // Dead iceoryx2 nodes of someone else's: no publisher of the run.
                        continue;
                    }
                    // A hang is noticed its hang limit (`value`, s) after the process last
                    // answered.
                    let hang = if what == Lifecycle::Hung {
                        cycles_in(e.value)
                    } else {
                        0
                    };
                    windows.push(Window {
                        process,
                        what,
                        first: cycle.saturating_sub(reach.saturating_add(hang)),
                        last: cycle.saturating_add(reach),
                    });
                }
            }
        }
        Clues {
            refused,
            dropped: dropped.merged(),
            skipped: skipped.merged(),
            windows,
            invalid,
            ends,
            reach,
        }
    }

    /// What explains the missing cycle `k` of `topic` on its own, with the records that say
    /// so.
    fn at(&self, topic: CycleTopic, k: u64) -> Finding {
        let publisher = topic.publisher();
        if self.refused.get(&topic).is_some_and(|s| s.contains(&k)) {
            return Some((Found::Refused, Evidence::default()));
        }
        if topic.droppable() {
            if let Some(ev) = self.dropped.at(publisher, k) {
                return Some((Found::Dropped(publisher), ev));
            }
        }
        if let Some(ev) = self.skipped.at(publisher, k) {
            return Some((Found::Skipped(publisher), ev));
        }
        if topic == CycleTopic::Nav {
            if let Some(ev) = self.skipped.at(ProcessKind::Logger, k) {
                return Some((Found::NotReceived, ev));
            }
        }
        None
    }

    /// The missing cycles `a` to `b` of `topic` as ranges with their reasons; `last` is the
    /// run's last logged cycle.
    pub(super) fn explain(
        &self,
        topic: CycleTopic,
        a: u64,
        b: u64,
        last: u64,
    ) -> Vec<MissingRange> {
        // Cycle by cycle first, neighbours with the same finding joined.
        let mut pieces: Vec<(u64, u64, Finding)> = Vec::new();
        for k in a..=b {
            let found = self.at(topic, k);
            match pieces.last_mut() {
                Some((_, end, prev)) if prev.map(|p| p.0) == found.map(|f| f.0) => {
                    *end = k;
                    if let (Some(p), Some(f)) = (prev.as_mut(), found) {
                        p.1 = p.1.or(f.1);
                    }
                }
                _ => pieces.push((k, k, found)),
            }
        }
        pieces
            .into_iter()
            .map(|(first, end, found)| MissingRange {
                first,
                last: end,
                reason: match found {
                    Some((Found::Refused, _)) => GapReason::Refused,
                    Some((Found::Dropped(process), evidence)) => {
                        GapReason::Dropped { process, evidence }
                    }
                    Some((Found::Skipped(process), evidence)) => {
                        GapReason::Skipped { process, evidence }
                    }
                    Some((Found::NotReceived, evidence)) => GapReason::NotReceived { evidence },
                    None => self.of_run(topic, first, end, last),
                },
            })
            .collect()
    }

    /// The reason for a run of cycles `a` to `b` of `topic` that no single-cycle evidence
    /// explains.
    fn of_run(&self, topic: CycleTopic, a: u64, b: u64, last: u64) -> GapReason {
        if self
            .invalid
            .iter()
            .any(|(t, first, end)| *t == topic && *first <= b && *end >= a)
        {
            return GapReason::Invalid {
                process: topic.publisher(),
            };
        }
        let mut suspects = vec![topic.publisher()];
        for p in [ProcessKind::Plant, ProcessKind::Logger] {
            if !suspects.contains(&p) {
                suspects.push(p);
            }
        }
        for process in suspects {
            let mut events: Vec<Lifecycle> = self
                .windows
                .iter()
                .filter(|w| w.process == process && w.first <= b && w.last >= a)
                .map(|w| w.what)
                .collect();
            if !events.is_empty() {
                events.sort_unstable();
                events.dedup();
                return GapReason::Down { process, events };
            }
        }
        if b == last && self.ends.iter().any(|&c| a.saturating_add(self.reach) >= c) {
            return GapReason::RunEnded;
        }
        GapReason::Unexplained
    }
}

/// The last cycle a deadline-miss event says `e.process` went past, from the event's cycle
/// (`header.cycle`, the first) on: one miss that skipped cycles says "skipped N cycle(s) (a to
/// b)"; with `batches`, the event that sums the misses beyond the rate says "cycles a to b: ...
/// missed N more deadline(s)". The last cycle is carried by the text alone (`value` is a
/// time), so the text is read for it. `None` for any other deadline miss.
pub(super) fn skip_last(e: &SupervisorEvent, batches: bool) -> Option<u64> {
    let text = e.text();
    let span = if let Some((_, rest)) = text.split_once(" cycle(s) (") {
        rest.split_once(')')?.0.to_string()
    } else if batches && text.contains(" more deadline(s)") {
        text.strip_prefix("cycles ")?.split_once(':')?.0.to_string()
    } else {
        return None;
    };
    let (_, last) = span.split_once(" to ")?;
    let last: u64 = last.trim().parse().ok()?;
    (last >= e.header.cycle).then_some(last)
}
