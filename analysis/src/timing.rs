//! Deadlines and the timing report: what every cycle cost, per stage, per hop and end to end.
//!
//! [`TimingReport`] is fed the [`StageTiming`] sample of every process and cycle and the
//! publish stamp of every navigation sample; it checks each against the [`Budgets`] as it
//! arrives (a [`Miss`]) and summarises the run as [`TimingSummary`]: distributions of execution
//! time, input-to-output latency, transport latency per hop and end-to-end latency, misses per
//! stage, and the share of the control period each process used. It keeps the distributions
//! in [`LatencyHistogram`]s, so its memory does not grow with the length of the run.

pub use crate::distribution::Distribution;
use crate::histogram::LatencyHistogram;
use ipc_types::{ProcessKind, StageTiming};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The processes that report timing, in pipeline order.
pub const TIMED: [ProcessKind; 5] = [
    ProcessKind::Plant,
    ProcessKind::Sonar,
    ProcessKind::Planner,
    ProcessKind::Autopilot,
    ProcessKind::Logger,
];

/// The deadlines a run is held to, ns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Budgets {
    /// Navigation state published to fin command received by the plant.
    pub end_to_end_ns: u64,
    /// Longest execution time of each process per cycle.
    pub stage_ns: BTreeMap<ProcessKind, u64>,
    pub period_ns: u64,
}

/// One deadline miss.
#[derive(Debug, Clone, PartialEq)]
pub struct Miss {
    pub cycle: u64,
    pub process: ProcessKind,
    /// True for the end-to-end deadline, false for the stage's own budget.
    pub end_to_end: bool,
    /// How long it took, ns; `None`: the fin command never came (the plant held the last one),
    /// or the stage skipped the cycle.
    pub took_ns: Option<u64>,
    pub budget_ns: u64,
    /// Above 0: the process went past this many cycles from `cycle` on without computing them,
    /// as its timing sample says (a real-time stage that fell behind went on with the newest
    /// input).
    pub skipped: u64,
}

impl std::fmt::Display for Miss {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = if self.end_to_end {
            "end-to-end deadline"
        } else {
            "budget"
        };
        if self.skipped > 0 {
            return write!(
                f,
                "cycle {}: {} skipped {} cycle(s) ({} to {}): no output, so no deadline met",
                self.cycle,
                self.process.name(),
                self.skipped,
                self.cycle,
                self.cycle + self.skipped - 1
            );
        }
        match self.took_ns {
            Some(took) => write!(
                f,
                "cycle {}: {} {what} missed: {:.1} us > {:.1} us",
                self.cycle,
                self.process.name(),
                took as f64 / 1e3,
                self.budget_ns as f64 / 1e3
            ),
            None => write!(
                f,
                "cycle {}: no fin command within the {what} of {:.1} us; the plant held the last good one",
                self.cycle,
                self.budget_ns as f64 / 1e3
            ),
        }
    }
}

/// The timing of one process over the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageSummary {
    pub process: ProcessKind,
    /// Input received to output ready.
    pub execution: Distribution,
    /// Newest input published to output sent.
    pub input_to_output: Distribution,
    /// Newest input published to input received: the hop into this process.
    pub transport: Distribution,
    pub budget_us: f64,
    /// Cycles that missed the budget: computed too slowly, or skipped.
    pub misses: u64,
    /// Of those, the cycles the process went past without computing them (as its timing
    /// samples say).
    pub skipped: u64,
    /// Mean execution time as a share of the control period.
    pub period_share: f64,
}

/// The timing of a whole run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimingSummary {
    pub period_us: f64,
    pub stages: Vec<StageSummary>,
    /// Navigation state published to fin command received by the plant.
    pub end_to_end: Distribution,
    pub end_to_end_deadline_us: f64,
    pub end_to_end_misses: u64,
    pub restarts: BTreeMap<ProcessKind, u32>,
}

#[derive(Default)]
struct StageSeries {
    execution: LatencyHistogram,
    input_to_output: LatencyHistogram,
    transport: LatencyHistogram,
    misses: u64,
    skipped: u64,
}

/// Collects a run's timing.
pub struct TimingReport {
    budgets: Budgets,
    stages: BTreeMap<ProcessKind, StageSeries>,
    /// Publish stamps of navigation samples whose plant timing has not arrived, by cycle.
    nav_published: BTreeMap<u64, u64>,
    /// Plant fin-received stamps whose navigation sample has not arrived, by cycle.
    fin_received: BTreeMap<u64, u64>,
    end_to_end: LatencyHistogram,
    /// Every end-to-end latency in the order paired, when asked for
    /// ([`TimingReport::keeping_end_to_end`]).
    end_to_end_series: Option<Vec<u64>>,
    end_to_end_misses: u64,
    restarts: BTreeMap<ProcessKind, u32>,
}

impl TimingReport {
    /// A report in fixed memory, however long the run (what the supervisor keeps).
    pub fn new(budgets: Budgets) -> TimingReport {
        TimingReport {
            budgets,
            stages: BTreeMap::new(),
            nav_published: BTreeMap::new(),
            fin_received: BTreeMap::new(),
            end_to_end: LatencyHistogram::default(),
            end_to_end_series: None,
            end_to_end_misses: 0,
            restarts: BTreeMap::new(),
        }
    }

    /// Also keeps every end-to-end latency ([`TimingReport::end_to_end_ns`]), for a tool that
    /// plots them; its memory then grows with the run.
    pub fn keeping_end_to_end(mut self) -> TimingReport {
        self.end_to_end_series = Some(Vec::new());
        self
    }

    /// Adds one timing sample; returns the misses it reveals.
    pub fn observe_stage(&mut self, t: &StageTiming) -> Vec<Miss> {
        let mut misses = Vec::new();
        let Some(process) = ProcessKind::from_u32(t.process) else {
            return misses;
        };
        let budget = self
            .budgets
            .stage_ns
            .get(&process)
            .copied()
            .unwrap_or(u64::MAX);
        let series = self.stages.entry(process).or_default();
        // The cycles the process says it went past, just before this one (what it reports,
        // not a gap in what arrived: an observer that lost samples is no stage that skipped).
        let skipped = u64::from(t.skipped);
        if skipped > 0 {
            series.skipped += skipped;
            series.misses += skipped;
            misses.push(Miss {
                cycle: t.header.cycle.saturating_sub(skipped),
                process,
                end_to_end: false,
                took_ns: None,
                budget_ns: budget,
                skipped,
            });
        }
        series.execution.record(t.exec_ns);
        if t.input_published_ns > 0 {
            series
                .input_to_output
                .record(t.output_sent_ns.saturating_sub(t.input_published_ns));
            series
                .transport
                .record(t.input_received_ns.saturating_sub(t.input_published_ns));
        }
        if t.exec_ns > budget {
            series.misses += 1;
            misses.push(Miss {
                cycle: t.header.cycle,
                process,
                end_to_end: false,
                took_ns: Some(t.exec_ns),
                budget_ns: budget,
                skipped: 0,
            });
        }
        if process == ProcessKind::Plant {
            // The plant reports its cycles in order: a navigation stamp of an earlier cycle
            // still waiting will never be paired (its timing was lost to a restart).
            self.nav_published = self.nav_published.split_off(&t.header.cycle);
        }
        if process == ProcessKind::Plant && t.flags & ipc_types::timing_flags::FIN_MISSED != 0 {
            self.nav_published.remove(&t.header.cycle);
            self.end_to_end_misses += 1;
            misses.push(Miss {
                cycle: t.header.cycle,
                process,
                end_to_end: true,
                took_ns: None,
                budget_ns: self.budgets.end_to_end_ns,
                skipped: 0,
            });
        } else if process == ProcessKind::Plant && t.input_received_ns > 0 {
            let cycle = t.header.cycle;
            match self.nav_published.remove(&cycle) {
                Some(published) => {
                    misses.extend(self.end_to_end_of(cycle, published, t.input_received_ns))
                }
                None => {
                    self.fin_received.insert(cycle, t.input_received_ns);
                }
            }
        }
        misses
    }

    /// Adds the publish stamp of the navigation sample of `cycle`.
    pub fn observe_nav(&mut self, cycle: u64, published_ns: u64) -> Vec<Miss> {
        // Navigation samples come in order: a fin stamp of an earlier cycle still waiting
        // lost its navigation sample and will never be paired.
        self.fin_received = self.fin_received.split_off(&cycle);
        match self.fin_received.remove(&cycle) {
            Some(received) => self
                .end_to_end_of(cycle, published_ns, received)
                .into_iter()
                .collect(),
            None => {
                self.nav_published.insert(cycle, published_ns);
                Vec::new()
            }
        }
    }

    fn end_to_end_of(&mut self, cycle: u64, published: u64, received: u64) -> Option<Miss> {
        let took = received.saturating_sub(published);
        self.end_to_end.record(took);
        if let Some(series) = self.end_to_end_series.as_mut() {
            series.push(took);
        }
        (took > self.budgets.end_to_end_ns).then(|| {
            self.end_to_end_misses += 1;
            Miss {
                cycle,
                process: ProcessKind::Plant,
                end_to_end: true,
                took_ns: Some(took),
                budget_ns: self.budgets.end_to_end_ns,
                skipped: 0,
            }
        })
    }

    /// The end-to-end latencies paired so far, ns, in the order they were paired: empty
    /// unless the report was made [`TimingReport::keeping_end_to_end`].
    pub fn end_to_end_ns(&self) -> &[u64] {
        self.end_to_end_series.as_deref().unwrap_or(&[])
    }

    /// Stamps waiting for their partner, navigation and fin: bounded by the cycles in flight.
    pub fn waiting(&self) -> (usize, usize) {
        (self.nav_published.len(), self.fin_received.len())
    }

    /// Counts a restart of `process`.
    pub fn restarted(&mut self, process: ProcessKind) {
        *self.restarts.entry(process).or_default() += 1;
    }

    pub fn summary(&self) -> TimingSummary {
        let period = self.budgets.period_ns as f64;
        let stages = TIMED
            .iter()
            .filter_map(|p| {
                let s = self.stages.get(p)?;
                let execution = s.execution.distribution();
                Some(StageSummary {
                    process: *p,
                    period_share: execution.mean_us * 1e3 / period,
                    execution,
                    input_to_output: s.input_to_output.distribution(),
                    transport: s.transport.distribution(),
                    budget_us: self
                        .budgets
                        .stage_ns
                        .get(p)
                        .map_or(f64::INFINITY, |b| *b as f64 / 1e3),
                    misses: s.misses,
                    skipped: s.skipped,
                })
            })
            .collect();
        TimingSummary {
            period_us: period / 1e3,
            stages,
            end_to_end: self.end_to_end.distribution(),
            end_to_end_deadline_us: self.budgets.end_to_end_ns as f64 / 1e3,
            end_to_end_misses: self.end_to_end_misses,
            restarts: self.restarts.clone(),
        }
    }
}

impl std::fmt::Display for TimingSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "  timing (us)     {:>9} {:>9} {:>9} {:>9}   {:>9} {:>9}   {:>9} {:>7} {:>7} {:>7}",
            "exec p50",
            "p99",
            "p99.9",
            "max",
            "in->out",
            "hop p99",
            "budget",
            "misses",
            "skipped",
            "period"
        )?;
        for s in &self.stages {
            writeln!(
                f,
                "  {:<14} {:>9.1} {:>9.1} {:>9.1} {:>9.1}   {:>9.1} {:>9.1}   {:>9.1} {:>7} {:>7} {:>6.1}%",
                s.process.name(),
                s.execution.p50_us,
                s.execution.p99_us,
                s.execution.p999_us,
                s.execution.max_us,
                s.input_to_output.p99_us,
                s.transport.p99_us,
                s.budget_us,
                s.misses,
                s.skipped,
                s.period_share * 100.0
            )?;
        }
        let e = &self.end_to_end;
        writeln!(
            f,
            "  {:<14} {:>9.1} {:>9.1} {:>9.1} {:>9.1}   {:>9} {:>9}   {:>9.1} {:>7}",
            "end to end",
            e.p50_us,
            e.p99_us,
            e.p999_us,
            e.max_us,
            "",
            "",
            self.end_to_end_deadline_us,
            self.end_to_end_misses
        )?;
        for (process, count) in &self.restarts {
            writeln!(f, "  restarts        {}: {count}", process.name())?;
        }
        Ok(())
    }
}

/// What the supervisor publishes for the deadline misses it sees: each one, up to a rate
/// per process, and past it the rest in one event per process and second, so that a run
/// missing every deadline at 10 kHz writes a few events a second, not tens of thousands
/// (every miss is counted in the timing report all the same).
#[derive(Debug, Clone, PartialEq)]
pub enum MissEvent {
    One(Miss),
    Many(MissBatch),
}

/// Misses of one process past the rate, in one event.
#[derive(Debug, Clone, PartialEq)]
pub struct MissBatch {
    pub process: ProcessKind,
    pub first_cycle: u64,
    pub last_cycle: u64,
    /// Cycles missed (a run of skipped cycles counts each).
    pub cycles: u64,
    /// The longest time taken among them, ns (`None`: none of them had one).
    pub worst_ns: Option<u64>,
    /// The rate of single events, per second.
    pub per_second: u32,
}

impl std::fmt::Display for MissBatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "cycles {} to {}: {} missed {} more deadline(s), beyond the {} a second reported one by one",
            self.first_cycle,
            self.last_cycle,
            self.process.name(),
            self.cycles,
            self.per_second
        )?;
        match self.worst_ns {
            Some(ns) => write!(f, " (worst {:.1} us)", ns as f64 / 1e3),
            None => Ok(()),
        }
    }
}

/// One process's window of [`MissEvents`].
#[derive(Debug, Clone)]
struct MissWindow {
    process: ProcessKind,
    started_ns: u64,
    sent: u32,
    held: Option<MissBatch>,
}

/// The rate limiter of deadline-miss events (see [`MissEvent`]): a window of a second per
/// process, opened by its first miss.
#[derive(Debug, Clone)]
pub struct MissEvents {
    per_second: u32,
    windows: Vec<MissWindow>,
}

const SECOND_NS: u64 = 1_000_000_000;

impl MissEvents {
    /// At most `per_second` single events per process and second.
    pub fn new(per_second: u32) -> MissEvents {
        MissEvents {
            per_second,
            windows: Vec::new(),
        }
    }

    /// `miss`, seen at `now_ns` (any monotonic clock), once [`Self::due`] has closed the
    /// windows ended by then: the event to publish now, if it is one of the rate's.
    pub fn admit(&mut self, miss: Miss, now_ns: u64) -> Option<MissEvent> {
        let per_second = self.per_second;
        let index = match self.windows.iter().position(|w| w.process == miss.process) {
            Some(i) => i,
            None => {
                self.windows.push(MissWindow {
                    process: miss.process,
                    started_ns: now_ns,
                    sent: 0,
                    held: None,
                });
                self.windows.len() - 1
            }
        };
        let window = &mut self.windows[index];
        if window.sent < per_second {
            window.sent += 1;
            return Some(MissEvent::One(miss));
        }
        let cycles = miss.skipped.max(1);
        let last = miss.cycle + cycles - 1;
        match &mut window.held {
            Some(batch) => {
                batch.first_cycle = batch.first_cycle.min(miss.cycle);
                batch.last_cycle = batch.last_cycle.max(last);
                batch.cycles += cycles;
                batch.worst_ns = batch.worst_ns.max(miss.took_ns);
            }
            None => {
                window.held = Some(MissBatch {
                    process: miss.process,
                    first_cycle: miss.cycle,
                    last_cycle: last,
                    cycles,
                    worst_ns: miss.took_ns,
                    per_second,
                })
            }
        }
        None
    }

    /// The batches of the windows that have ended by `now_ns`; those windows close.
    pub fn due(&mut self, now_ns: u64) -> Vec<MissEvent> {
        let mut out = Vec::new();
        self.windows.retain_mut(|w| {
            if now_ns.saturating_sub(w.started_ns) < SECOND_NS {
                return true;
            }
            out.extend(w.held.take().map(MissEvent::Many));
            false
        });
        out
    }

    /// Every batch still held (the run ends).
    pub fn flush(&mut self) -> Vec<MissEvent> {
        self.windows
            .drain(..)
            .filter_map(|w| w.held.map(MissEvent::Many))
            .collect()
    }
}

#[cfg(test)]
mod tests;
