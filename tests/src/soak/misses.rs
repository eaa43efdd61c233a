//! The deadline misses of a soak, each paired with what the machine did at that moment: the
//! run's log files read for the supervisor's events ([`read_logs`]), the stalls that overlap a
//! cycle, each cycle's slack ([`Slacks`]) and the misses themselves ([`misses_of`]).

use super::launch::SoakError;
use super::probe::Stall;
use super::report::{MissReport, ProcessReport};
use auv_analysis::TimingSummary;
use ipc_types::{event_kind, SupervisorEvent, Topic};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Deadline misses listed in the report.
pub(super) const MAX_MISSES: usize = 10_000;

/// What the run's log files hold for the report.
pub(super) struct Logs {
    pub(super) bytes: u64,
    pub(super) chunks: u64,
    /// The supervisor's events, each once, in the order they were published.
    pub(super) events: Vec<auv_logger::LoggedMessage>,
}

/// The size of every log file, its chunks, and the supervisor's events (a restarted logger
/// begins its file with the newest sample of every topic, so an event may be in two files).
pub(super) fn read_logs(files: &[PathBuf]) -> Result<Logs, SoakError> {
    let mut logs = Logs {
        bytes: 0,
        chunks: 0,
        events: Vec::new(),
    };
    for log in files {
        logs.bytes += std::fs::metadata(log)
            .map_err(|source| SoakError::Io {
                path: log.clone(),
                source,
            })?
            .len();
        let file = auv_logger::LogFile::open(log)?;
        logs.chunks += u64::from(file.summary()?.chunk_count);
        logs.events
            .extend(file.messages_on(|topic| topic == SupervisorEvent::NAME)?);
    }
    let stamp = |e: &auv_logger::LoggedMessage| crate::stamp_ns(&e.json["header"]["publish_ns"]);
    logs.events.sort_by_key(stamp);
    logs.events.dedup_by_key(|e| stamp(e));
    Ok(logs)
}

/// The longest of `stalls` that overlapped `from..to` (CLOCK_MONOTONIC ns), ms.
pub(super) fn worst_stall_ms(stalls: &[Stall], from: u64, to: u64) -> Option<f64> {
    overlapping(stalls, from, to).reduce(f64::max)
}

/// The stalls among `stalls` overlapping `from..to` (CLOCK_MONOTONIC ns), added up, ms.
pub(super) fn total_stall_ms(stalls: &[Stall], from: u64, to: u64) -> Option<f64> {
    overlapping(stalls, from, to).reduce(|a, b| a + b)
}

pub(super) fn overlapping(stalls: &[Stall], from: u64, to: u64) -> impl Iterator<Item = f64> + '_ {
    stalls
        .iter()
        .filter(move |s| s.woke_ns >= from && s.woke_ns - s.late_ns <= to)
        .map(|s| s.late_ns as f64 / 1e6)
}

/// What a cycle can spare before it misses, µs: each budget less the run's median of what it
/// measures, from the timing report.
#[derive(Debug, Clone, Default)]
pub(super) struct Slacks {
    pub(super) end_to_end_us: f64,
    pub(super) stage_us: BTreeMap<String, f64>,
}

impl Slacks {
    pub(super) fn of(timing: &TimingSummary) -> Slacks {
        Slacks {
            end_to_end_us: timing.end_to_end_deadline_us - timing.end_to_end.p50_us,
            stage_us: timing
                .stages
                .iter()
                .map(|s| {
                    (
                        s.process.name().to_string(),
                        s.budget_us - s.execution.p50_us,
                    )
                })
                .collect(),
        }
    }

    /// The slack of a miss by `process` whose supervisor text is `text`, µs.
    pub(super) fn of_miss(&self, process: &str, text: &str) -> Option<f64> {
        // The supervisor's words for an end-to-end miss: a late or a missing fin command.
        if text.contains("end-to-end") {
            Some(self.end_to_end_us)
        } else {
            self.stage_us.get(process).copied()
        }
    }
}

/// The deadline misses among `events`, each with what the machine did at that moment: the
/// loop's probe's `loop_stalls` during the cycle, added up, against the cycle's slack and,
/// for the logger, the longest of `logger_stalls` (of its CPU) until the miss was reported
/// and how long it waited for a CPU around it. `origin_ns` is the soak's time origin in
/// CLOCK_MONOTONIC ns.
pub(super) fn misses_of(
    events: &[auv_logger::LoggedMessage],
    loop_stalls: &[Stall],
    logger_stalls: &[Stall],
    processes: &[ProcessReport],
    slacks: &Slacks,
    period_us: f64,
    origin_ns: u64,
) -> Vec<MissReport> {
    let period_ns = (period_us * 1e3) as u64;
    let field = |e: &serde_json::Value, key: &str| e[key].as_u64().unwrap_or(u64::MAX);
    let run_started_ns = events
        .iter()
        .find(|e| field(&e.json, "kind") == u64::from(event_kind::RUN_STARTED))
        .and_then(|e| crate::stamp_ns(&e.json["header"]["publish_ns"]));
    events
        .iter()
        .filter(|e| field(&e.json, "kind") == u64::from(event_kind::DEADLINE_MISS))
        .take(MAX_MISSES)
        .map(|e| {
            let cycle = e.json["header"]["cycle"].as_u64().unwrap_or(0);
            let process = ipc_types::ProcessKind::from_u32(field(&e.json, "process") as u32)
                .map_or("?", |p| p.name())
                .to_string();
            // Cycle k starts k periods after the run started and is done within two periods.
            let tick = run_started_ns.map(|t0| t0 + cycle * period_ns);
            let loop_cpu_stall_ms =
                tick.and_then(|tick| total_stall_ms(loop_stalls, tick, tick + 2 * period_ns));
            let text = e.json["text"].as_str().unwrap_or("").to_string();
            let slack_ms = slacks.of_miss(&process, &text).map(|us| us / 1e3);
            // The logger writes a cycle some time after it: until the supervisor saw the miss.
            let reported = crate::stamp_ns(&e.json["header"]["publish_ns"]).unwrap_or(0);
            let logger_cpu_stall_ms = tick
                .filter(|_| process == "logger")
                .and_then(|tick| worst_stall_ms(logger_stalls, tick, reported));
            let logger_run_queue_ms = tick.filter(|_| process == "logger").and_then(|tick| {
                let at_s = tick.saturating_sub(origin_ns) as f64 / 1e9;
                processes
                    .iter()
                    .filter(|p| p.name == "logger")
                    .find_map(|p| p.run_queue_ms_at(at_s))
            });
            let machine_stalled = if process == "logger" {
                [logger_run_queue_ms, logger_cpu_stall_ms]
                    .iter()
                    .flatten()
                    .any(|ms| ms * 1e3 > period_us)
            } else {
                matches!((loop_cpu_stall_ms, slack_ms), (Some(stall), Some(slack)) if stall >= slack)
            };
            // "cycle K: P skipped N cycle(s) ..." and "cycles K to L: P missed N more
            // deadline(s) ...": one event for N missed cycles.
            let cycles = text
                .split_once(" skipped ")
                .or_else(|| text.split_once(" missed "))
                .and_then(|(_, rest)| rest.split_whitespace().next())
                .and_then(|n| n.parse().ok())
                .unwrap_or(1);
            MissReport {
                cycle,
                cycles,
                process,
                text,
                loop_cpu_stall_ms,
                slack_ms,
                logger_cpu_stall_ms,
                logger_run_queue_ms,
                machine_stalled,
            }
        })
        .collect()
}
