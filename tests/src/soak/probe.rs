//! The machine's own stalls: a [`Probe`] thread on one CPU that wakes every millisecond at an
//! absolute time and records each late wake-up ([`Stall`]), the steal time of every CPU, and the
//! CPU a process may run on.

use super::report::CpuReport;
use auv_runtime::monotonic_ns;
use rustix::process::Pid;
use rustix::thread::{clock_nanosleep_absolute, ClockId, CpuSet, Timespec};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A wake-up of the probe this much later than asked for is a stall of the machine, ns: far
/// beyond what a sleeping thread of the highest priority on an idle CPU sees (microseconds),
/// a tenth of the end-to-end deadline of a 50 Hz loop.
pub const STALL_NS: u64 = 1_000_000;

/// The probe's period, ns.
pub(super) const PROBE_PERIOD_NS: u64 = 1_000_000;

/// The probe's SCHED_FIFO priority: the lowest, so every process of the control loop (which
/// runs at a higher one) preempts it and it never delays a cycle.
pub(super) const PROBE_PRIORITY: i32 = 1;

/// Stalls kept for the report (an hour of a very bad machine stays well below this).
pub(super) const MAX_STALLS: usize = 100_000;

/// A stall of the probe's CPU: it woke `late_ns` after it asked, at `woke_ns` (CLOCK_MONOTONIC).
#[derive(Debug, Clone, Copy)]
pub(super) struct Stall {
    pub(super) woke_ns: u64,
    pub(super) late_ns: u64,
}

pub(super) struct ProbeResult {
    pub(super) fifo: bool,
    pub(super) stalls: Vec<Stall>,
    pub(super) count: usize,
    pub(super) worst_ns: u64,
}

impl ProbeResult {
    pub(super) fn report(&self, cpu: usize) -> CpuReport {
        CpuReport {
            cpu,
            fifo: self.fifo,
            stalls: self.count,
            worst_stall_ms: self.worst_ns as f64 / 1e6,
        }
    }
}

/// A thread on one CPU that wakes at every millisecond and notes how late it woke.
pub(super) struct Probe {
    pub(super) stop: Arc<AtomicBool>,
    pub(super) thread: std::thread::JoinHandle<ProbeResult>,
}

impl Probe {
    pub(super) fn start(cpu: usize) -> Probe {
        let stop = Arc::new(AtomicBool::new(false));
        let stopping = Arc::clone(&stop);
        let thread = std::thread::spawn(move || {
            let mut set = CpuSet::new();
            set.set(cpu);
            // On the CPU if it may; measured wherever it runs otherwise.
            let _ = rustix::thread::sched_setaffinity(None, &set);
            let param = libc::sched_param {
                sched_priority: PROBE_PRIORITY,
            };
            // SAFETY: sched_setscheduler on the calling thread with a valid parameter.
            let fifo = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) == 0 };
            let mut result = ProbeResult {
                fifo,
                stalls: Vec::new(),
                count: 0,
                worst_ns: 0,
            };
            let mut next = monotonic_ns();
            while !stopping.load(Ordering::Relaxed) {
                next += PROBE_PERIOD_NS;
                let at = Timespec {
                    tv_sec: (next / 1_000_000_000) as i64,
                    tv_nsec: (next % 1_000_000_000) as i64,
                };
                // An interrupted sleep wakes early, which is no stall.
                let _ = clock_nanosleep_absolute(ClockId::Monotonic, &at);
                let woke = monotonic_ns();
                let late = woke.saturating_sub(next);
                result.worst_ns = result.worst_ns.max(late);
                if late > STALL_NS {
                    result.count += 1;
                    if result.stalls.len() < MAX_STALLS {
                        result.stalls.push(Stall {
                            woke_ns: woke,
                            late_ns: late,
                        });
                    }
                    // One stall is one record, not one per missed period.
                    next = woke;
                }
            }
            result
        });
        Probe { stop, thread }
    }

    pub(super) fn finish(self) -> ProbeResult {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap_or(ProbeResult {
            fifo: false,
            stalls: Vec::new(),
            count: 0,
            worst_ns: 0,
        })
    }
}

/// Steal time of every CPU so far (`/proc/stat`), ms.
pub(super) fn steal_ms() -> Vec<f64> {
    let ticks_per_s = rustix::param::clock_ticks_per_second().max(1) as f64;
    let Ok(stat) = std::fs::read_to_string("/proc/stat") else {
        return Vec::new();
    };
    stat.lines()
        .filter(|l| l.starts_with("cpu") && l.as_bytes().get(3).is_some_and(u8::is_ascii_digit))
        .map(|l| {
            // cpuN user nice system idle iowait irq softirq steal ...
            let steal = l
                .split_whitespace()
                .nth(8)
                .and_then(|v| v.parse::<f64>().ok());
            steal.unwrap_or(0.0) / ticks_per_s * 1e3
        })
        .collect()
}

/// The first CPU process `pid` may run on.
pub(super) fn cpu_of(pid: u32) -> Option<usize> {
    let pid = Pid::from_raw(i32::try_from(pid).ok()?)?;
    let set = rustix::thread::sched_getaffinity(Some(pid)).ok()?;
    (0..CpuSet::MAX_CPU).find(|c| set.is_set(*c))
}
