//! What a soak measured ([`SoakReport`]: per process, per deadline miss, of the machine) and
//! what of it fails the soak ([`SoakReport::problems`], [`SoakReport::stack_problems`]), with
//! the memory growth each process is allowed ([`anon_growth_allowed_kb`]).

use auv_analysis::histogram::LatencyHistogram;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// One reading of a process.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MemorySample {
    /// Time since the run said that its processes had started, s.
    pub at_s: f64,
    pub vm_rss_kb: u64,
    pub rss_anon_kb: u64,
    /// Time the main thread spent waiting for a CPU so far (its `schedstat`), ns.
    pub run_queue_ns: u64,
}

/// One process of the run over the soak.
#[derive(Debug, Clone, Serialize)]
pub struct ProcessReport {
    /// `supervisor`, `logger`, `plant`, `sonar`, `planner` or `autopilot`.
    pub name: String,
    pub pid: u32,
    /// At the end of the warm-up.
    pub start: Option<MemorySample>,
    /// The last sample before the time limit.
    pub end: Option<MemorySample>,
    /// The largest RssAnon between the two, kB.
    pub peak_anon_kb: u64,
    /// Longest time waiting for a CPU within one sample period, ms.
    pub worst_run_queue_ms: f64,
    /// When the soak first saw it, s: 0 for the processes the run started with, later for
    /// one the supervisor started again.
    pub started_at_s: f64,
    /// When the process was no longer there, s (it died or was restarted).
    pub gone_at_s: Option<f64>,
    /// Every sample, one per sample period.
    pub samples: Vec<MemorySample>,
}

impl ProcessReport {
    pub(super) fn new(name: String, pid: u32, started_at_s: f64) -> ProcessReport {
        ProcessReport {
            name,
            pid,
            start: None,
            end: None,
            peak_anon_kb: 0,
            worst_run_queue_ms: 0.0,
            started_at_s,
            gone_at_s: None,
            samples: Vec::new(),
        }
    }

    /// Picks the start-up sample (`warm_up_s` after the process was first seen) and the end
    /// one (the last at `last_s` or before), and the figures between them.
    pub(super) fn settle(&mut self, warm_up_s: f64, last_s: f64, period_s: f64) {
        let warm_s = self.started_at_s + warm_up_s;
        self.start = self.samples.iter().find(|s| s.at_s >= warm_s).copied();
        self.end = self
            .samples
            .iter()
            .rev()
            .find(|s| s.at_s <= last_s)
            .copied();
        self.peak_anon_kb = self
            .samples
            .iter()
            .filter(|s| s.at_s >= warm_s && s.at_s <= last_s)
            .map(|s| s.rss_anon_kb)
            .max()
            .unwrap_or(0);
        // Per period: a late sample spreads its wait over the periods it spans.
        self.worst_run_queue_ms = self
            .samples
            .windows(2)
            .map(|w| {
                let periods = ((w[1].at_s - w[0].at_s) / period_s.max(1e-9)).max(1.0);
                w[1].run_queue_ns.saturating_sub(w[0].run_queue_ns) as f64 / 1e6 / periods
            })
            .fold(0.0, f64::max);
    }

    /// RssAnon at the end minus at start-up, kB.
    pub fn anon_growth_kb(&self) -> Option<i64> {
        Some(self.end?.rss_anon_kb as i64 - self.start?.rss_anon_kb as i64)
    }

    /// VmRSS at the end minus at start-up, kB.
    pub fn rss_growth_kb(&self) -> Option<i64> {
        Some(self.end?.vm_rss_kb as i64 - self.start?.vm_rss_kb as i64)
    }

    /// Time waiting for a CPU between the samples around `at_s`, ms.
    pub(super) fn run_queue_ms_at(&self, at_s: f64) -> Option<f64> {
        // The sampled interval that holds `at_s`; before the first sample (a miss in the run's
        // first moments), the first interval: the nearest second measured.
        let after = self.samples.iter().position(|s| s.at_s >= at_s)?.max(1);
        let before = self.samples.get(after - 1)?;
        let after = self.samples.get(after)?;
        Some(after.run_queue_ns.saturating_sub(before.run_queue_ns) as f64 / 1e6)
    }
}

/// One deadline miss the supervisor logged.
#[derive(Debug, Clone, Serialize)]
pub struct MissReport {
    pub cycle: u64,
    /// The cycles the event stands for: 1, or the cycles a stage skipped from `cycle` on.
    pub cycles: u64,
    pub process: String,
    pub text: String,
    /// How long the control loop's CPU was stalled during the cycle, ms: the probe's late
    /// wake-ups that overlapped it, added up.
    pub loop_cpu_stall_ms: Option<f64>,
    /// What the cycle could spare, ms: the missed budget less the run's median of what it
    /// measures (end-to-end latency, or the stage's execution time). A loop CPU stalled for at
    /// least this long accounts for the miss on its own.
    pub slack_ms: Option<f64>,
    /// For a logger miss: the longest stall of the logger's CPU between the start of the cycle
    /// and the supervisor's report of the miss, ms.
    pub logger_cpu_stall_ms: Option<f64>,
    /// For a logger miss: how long the logger waited for a CPU in the sample period of that
    /// cycle, ms.
    pub logger_run_queue_ms: Option<f64>,
    /// Whether the machine failed the process at that moment: the control loop's CPU stalled
    /// during the cycle for at least the cycle's slack (a stage or end-to-end miss); for a
    /// logger miss, its CPU stalled or the logger waited for a CPU longer than a control
    /// period.
    pub machine_stalled: bool,
}

/// What one probe saw of its CPU.
#[derive(Debug, Clone, Serialize)]
pub struct CpuReport {
    pub cpu: usize,
    /// Whether the probe ran SCHED_FIFO (else its stalls include ordinary scheduling).
    pub fifo: bool,
    /// Wake-ups of the probe later than [`STALL_NS`](super::STALL_NS).
    pub stalls: usize,
    /// The latest wake-up, ms.
    pub worst_stall_ms: f64,
}

/// What the machine itself did during the soak.
#[derive(Debug, Clone, Serialize)]
pub struct MachineReport {
    /// The control loop's CPU (the plant's).
    pub loop_cpu: CpuReport,
    /// The logger's CPU, when it is another.
    pub logger_cpu: Option<CpuReport>,
    /// Time each CPU was taken away by the hypervisor during the soak (`/proc/stat` steal), ms.
    pub steal_ms: Vec<f64>,
}

/// Everything a soak measured.
#[derive(Debug, Clone, Serialize)]
pub struct SoakReport {
    pub run_id: String,
    pub exit_code: Option<i32>,
    pub duration_s: f64,
    pub warm_up_s: f64,
    pub wall_s: f64,
    /// Cycles the run went through and the simulation time they covered (its summary).
    pub cycles: u64,
    pub sim_time_s: f64,
    pub path_length_m: f64,
    /// The control rate, Hz.
    pub rate_hz: f64,
    /// Deadline misses per stage (each against its budget), from the timing report.
    pub stage_misses: BTreeMap<String, u64>,
    pub end_to_end_misses: u64,
    pub end_to_end_p99_us: f64,
    pub end_to_end_max_us: f64,
    pub end_to_end_deadline_us: f64,
    pub restarts: BTreeMap<String, u32>,
    /// What the supervisor saw or did besides misses, as it printed it (`cycle N: ...`).
    pub incidents: Vec<String>,
    pub processes: Vec<ProcessReport>,
    pub log_files: Vec<PathBuf>,
    pub log_bytes: u64,
    pub log_bytes_per_minute: f64,
    /// Chunks in the log files (the logger closes one at least every second).
    pub chunks: u64,
    pub timing_report: PathBuf,
    pub misses: Vec<MissReport>,
    pub machine: MachineReport,
    /// Files of the run left in `/dev/shm` and the iceoryx2 root after it ended.
    pub leftover_files: Vec<PathBuf>,
    /// Processes of the run still alive after it ended.
    pub leftover_processes: Vec<String>,
    #[serde(skip)]
    pub stdout: String,
    #[serde(skip)]
    pub stderr: String,
}

impl SoakReport {
    /// Every deadline miss: stage budgets and end to end.
    pub fn total_misses(&self) -> u64 {
        self.stage_misses.values().sum::<u64>() + self.end_to_end_misses
    }

    /// What is wrong with the run, one line each; empty when it passed: it ran to its time
    /// limit through every cycle with the same processes and nothing for the supervisor to
    /// report (no death, hang, restart or refused sample), missed no deadline, no process grew
    /// its anonymous memory beyond [`anon_growth_allowed_kb`] after the warm-up, and it left
    /// no process or iceoryx2 file behind.
    pub fn problems(&self) -> Vec<String> {
        self.problems_with(Misses::Every)
    }

    /// [`SoakReport::problems`], but for the misses the machine accounts for on its own
    /// ([`MissReport::machine_stalled`]: the control loop's CPU was taken away for longer than
    /// the cycle could spare, or the logger kept from a CPU for longer than a period): what
    /// the stack is to blame for on a machine whose host takes its CPUs away.
    pub fn stack_problems(&self) -> Vec<String> {
        self.problems_with(Misses::NotTheMachines)
    }

    pub(super) fn problems_with(&self, misses: Misses) -> Vec<String> {
        let mut problems = Vec::new();
        if self.exit_code != Some(TIME_LIMIT_EXIT) {
            problems.push(format!(
                "exit code {:?}, not {TIME_LIMIT_EXIT} (the time limit)",
                self.exit_code
            ));
        }
        let expected = (self.duration_s * self.rate_hz).round() as u64;
        if self.cycles < expected {
            problems.push(format!("{} cycles of {expected}", self.cycles));
        }
        // The vehicle cruises at about 3 m/s; a mission that runs covers a third of that.
        if self.path_length_m < MIN_MEAN_SPEED_MPS * self.sim_time_s {
            problems.push(format!(
                "{:.0} m flown in {:.0} s: the mission did not run",
                self.path_length_m, self.sim_time_s
            ));
        }
        match misses {
            Misses::Every if self.total_misses() > 0 => problems.push(format!(
                "{} deadline misses (stages {:?}, end to end {})",
                self.total_misses(),
                self.stage_misses,
                self.end_to_end_misses
            )),
            Misses::Every => {}
            Misses::NotTheMachines => {
                // Misses beyond the listed ones cannot be checked against the machine.
                let listed: u64 = self.misses.iter().map(|m| m.cycles).sum();
                let unlisted = self.total_misses().saturating_sub(listed);
                if unlisted > 0 {
                    problems.push(format!("{unlisted} deadline misses beyond the listed ones"));
                }
                for miss in self.misses.iter().filter(|m| !m.machine_stalled) {
                    problems.push(format!(
                        "a miss the machine does not explain: {} (loop CPU stalled {:?} ms, slack {:?} ms)",
                        miss.text, miss.loop_cpu_stall_ms, miss.slack_ms
                    ));
                }
            }
        }
        if !self.restarts.is_empty() {
            problems.push(format!("restarts {:?}", self.restarts));
        }
        for incident in &self.incidents {
            problems.push(format!("the supervisor said: {incident}"));
        }
        for p in &self.processes {
            if let Some(t) = p.gone_at_s.filter(|t| *t < self.duration_s - 1.0) {
                problems.push(format!("{} (pid {}) gone at {t:.1} s", p.name, p.pid));
            }
            match p.anon_growth_kb() {
                None => problems.push(format!("{}: no memory sample after the warm-up", p.name)),
                Some(g) => {
                    let allowed = anon_growth_allowed_kb(&p.name, self.chunks);
                    if g > allowed {
                        problems.push(format!(
                            "{}: RssAnon grew {g} kB after the warm-up, more than {allowed} kB",
                            p.name
                        ));
                    }
                }
            }
        }
        if !self.leftover_files.is_empty() {
            problems.push(format!("files left: {:?}", self.leftover_files));
        }
        if !self.leftover_processes.is_empty() {
            problems.push(format!("processes left: {:?}", self.leftover_processes));
        }
        problems
    }
}

/// Which misses are problems.
#[derive(Clone, Copy)]
pub(super) enum Misses {
    Every,
    NotTheMachines,
}

/// The least mean speed of a mission that runs, m/s.
pub(super) const MIN_MEAN_SPEED_MPS: f64 = 1.0;
/// `auv run`'s exit code for a run that reached its time limit.
pub(super) const TIME_LIMIT_EXIT: i32 = 3;

/// How much RssAnon process `name` may gain between the end of the warm-up and the last sample
/// of a run whose log has `chunks` chunks, kB.
///
/// Measured at 50 Hz on a machine busy enough to stall them, in 2-minute runs of the debug
/// build and an hour of the release build: the plant, sonar, planner and autopilot gained
/// exactly nothing after the warm-up. They are allowed [`NOISE_KB`], less than what a leak of
/// 12 bytes per cycle would add in a two-minute soak's 5,400 measured cycles. Two processes are
/// allowed more, neither of it per cycle:
/// - the supervisor's timing report counts every latency in histograms of fixed size
///   ([`TIMING_HISTOGRAMS`] of [`LatencyHistogram::BYTES`]); their pages are touched as the
///   run's latencies first reach a bucket the warm-up did not, so it may gain up to that
///   much, whatever the length of the run;
/// - the logger keeps every chunk's index until it writes the file's summary at the end (MCAP
///   puts the chunk indexes there), at most [`CHUNK_INDEX_BYTES`] per chunk (measured 0.5 to
///   1.4 kB), and its chunk buffers grow to the largest chunk so far: when the logger is held
///   up (waiting for a CPU) it drains a longer batch into a larger chunk, up to the sink's
///   chunk size ([`auv_logger::SinkOptions::DEFAULT_CHUNK_SIZE_BYTES`], then compressed:
///   twice that). An hour here: 2.5 to 2.9 MB of chunk indexes.
pub fn anon_growth_allowed_kb(name: &str, chunks: u64) -> i64 {
    let kb = |bytes: u64| (bytes / 1024) as i64;
    NOISE_KB
        + match name {
            "supervisor" => kb((TIMING_HISTOGRAMS * LatencyHistogram::BYTES) as u64),
            "logger" => {
                kb(CHUNK_INDEX_BYTES * chunks
                    + 2 * auv_logger::SinkOptions::DEFAULT_CHUNK_SIZE_BYTES)
            }
            _ => 0,
        }
}

/// What any process may gain after the warm-up without it being growth, kB: 16 pages.
pub const NOISE_KB: i64 = 64;
/// The supervisor's timing histograms: execution time, input-to-output and transport latency
/// of each of five processes and the end-to-end latency.
pub const TIMING_HISTOGRAMS: usize = 3 * auv_analysis::timing::TIMED.len() + 1;
/// What the logger's MCAP writer keeps per chunk for the summary, bytes: the chunk index with
/// its map of message index offsets, one per channel (16 of them), and allocation overhead.
pub const CHUNK_INDEX_BYTES: u64 = 2048;
