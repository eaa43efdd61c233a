//! The logger process's decisions, without its topics or its clock: when to close a chunk
//! ([`FlushSchedule`]), which samples of a per-cycle topic to keep ([`CycleFilter`]), the
//! logger's own timing samples for the cycles it wrote ([`OwnTiming`]) and the `foxglove.Log`
//! line of a supervisor event ([`event_line`]). The process feeds them what it read and the
//! time it read it; they answer.

use crate::foxglove::{FoxgloveTime, LogLevel, LogLine};
use ipc_types::{Header, ProcessKind, Severity, StageTiming, SupervisorEvent};
use std::time::Duration;

/// When the logger closes a chunk: at least every `wall_ns` of wall time and every `sim_ns` of
/// simulation time of the navigation states it writes (the cycles it reports written), so a
/// killed logger loses at most about that much of either.
#[derive(Debug, Clone, PartialEq)]
pub struct FlushSchedule {
    wall_ns: u64,
    sim_ns: u64,
    last_ns: u64,
    /// The simulation time up to which every navigation state written is in the file, ns.
    flushed_to_ns: u64,
    newest_ns: u64,
}

/// An interval of the logger's configuration that is not a positive, finite number of seconds.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key} must be positive, not {value_s}")]
pub struct IntervalError {
    pub key: &'static str,
    pub value_s: f64,
}

/// A positive, finite interval `value_s` (s) of the key `key`, in ns.
pub fn interval_ns(key: &'static str, value_s: f64) -> Result<u64, IntervalError> {
    if !(value_s.is_finite() && value_s > 0.0) {
        return Err(IntervalError { key, value_s });
    }
    Ok((value_s * 1e9) as u64)
}

impl FlushSchedule {
    /// A schedule of the two intervals, ns, whose last flush was at `now_ns`.
    pub fn new(wall_ns: u64, sim_ns: u64, now_ns: u64) -> FlushSchedule {
        FlushSchedule {
            wall_ns,
            sim_ns,
            last_ns: now_ns,
            flushed_to_ns: 0,
            newest_ns: 0,
        }
    }

    /// Notes the newest navigation state's simulation time written (ns, if a batch wrote any)
    /// and says whether a flush is due at `now_ns`; when it is, the flush is taken as done now.
    pub fn due(&mut self, now_ns: u64, newest_nav_sim_ns: Option<u64>) -> bool {
        self.newest_ns = self.newest_ns.max(newest_nav_sim_ns.unwrap_or(0));
        let due = now_ns.saturating_sub(self.last_ns) >= self.wall_ns
            || self.newest_ns.saturating_sub(self.flushed_to_ns) >= self.sim_ns;
        if due {
            self.last_ns = now_ns;
            self.flushed_to_ns = self.newest_ns;
        }
        due
    }

    /// Wall time from `now_ns` until the next flush is due by the wall clock (at least 1 ns).
    pub fn until_due(&self, now_ns: u64) -> Duration {
        let since = now_ns.saturating_sub(self.last_ns);
        Duration::from_nanos(self.wall_ns.saturating_sub(since).max(1))
    }
}

/// Keeps one sample per cycle on a topic that has one per cycle: a process restarted where the
/// run stood publishes that cycle again, and the log keeps it once.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CycleFilter {
    newest: Option<u64>,
}

impl CycleFilter {
    /// Whether to write the sample of `cycle`: a cycle newer than every one written so far.
    pub fn admit(&mut self, cycle: u64) -> bool {
        if self.newest.is_some_and(|n| cycle <= n) {
            return false;
        }
        self.newest = Some(cycle);
        true
    }
}

/// The logger's own timing: one sample per navigation state written, each charged its share
/// of the batch's time, with the cycles it never received counted as skipped.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OwnTiming {
    /// The newest navigation cycle written: a later one that is not the next says how many the
    /// logger never received.
    newest_nav: Option<u64>,
}

impl OwnTiming {
    /// The timing samples of a batch that wrote the navigation states of `headers`, received
    /// at `received_ns` and in the file (or its open chunk) at `sent_ns`.
    pub fn samples(
        &mut self,
        headers: &[Header],
        received_ns: u64,
        sent_ns: u64,
    ) -> Vec<StageTiming> {
        let per_cycle_ns = sent_ns.saturating_sub(received_ns) / (headers.len() as u64).max(1);
        headers
            .iter()
            .map(|header| {
                let skipped = self.newest_nav.map_or(0, |n| {
                    u32::try_from(header.cycle.saturating_sub(n + 1)).unwrap_or(u32::MAX)
                });
                self.newest_nav = Some(header.cycle);
                let mut sample = StageTiming {
                    header: Header::new(header.cycle, header.sim_time_s),
                    process: ProcessKind::Logger as u32,
                    input_received_ns: received_ns,
                    output_sent_ns: sent_ns,
                    exec_ns: per_cycle_ns,
                    input_published_ns: header.publish_ns,
                    skipped,
                    ..StageTiming::default()
                };
                // Written as published, about now.
                sample.header.publish_ns = sent_ns;
                sample
            })
            .collect()
    }
}

/// The `foxglove.Log` line of a supervisor event logged at `time_ns`: its severity as the
/// level, its process as the name, its cycle and text as the message.
pub fn event_line(event: &SupervisorEvent, time_ns: u64) -> LogLine {
    let level = match ipc_types::event_kind::severity(event.kind) {
        Severity::Info => LogLevel::Info,
        Severity::Warning => LogLevel::Warning,
        Severity::Error => LogLevel::Error,
        Severity::Fatal => LogLevel::Fatal,
    };
    let process = ProcessKind::from_u32(event.process).map_or("unknown", ProcessKind::name);
    LogLine {
        timestamp: FoxgloveTime::from_ns(time_ns),
        level,
        message: format!("cycle {}: {}", event.header.cycle, event.text()),
        name: process.to_string(),
        file: String::new(),
        line: 0,
    }
}
