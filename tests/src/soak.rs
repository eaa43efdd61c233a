//! The soak: one long real-time run of the Fig. 17 mission, watched from outside. [`run_soak`]
//! derives the launch file ([`soak_launch`]: `launch/fig17.toml` in real time with the soak's
//! duration as time limit and a level leg appended far beyond reach, so the mission outlasts
//! the soak and one set of processes lives through all of it), runs `auv run` on it, samples
//! every process of the run (the supervisor and its five children) once per
//! [`SoakOptions::sample_period`] from `/proc/PID/status` (VmRSS, RssAnon) and the main
//! thread's `schedstat` (time spent waiting for a CPU), and meanwhile measures the machine
//! itself: a probe thread on the control loop's CPU (and one on the logger's) wakes every
//! millisecond at an absolute time and records each wake-up later than [`STALL_NS`], and the
//! steal time of every CPU is read from `/proc/stat` before and after. At the end it reads
//! the run's timing report (`<log>.timing.json`), its summary, the size of its log and the deadline misses the
//! supervisor logged, each with the machine's stall at that moment, and checks what the run
//! left behind. [`SoakReport`] holds all of it; its `Display` is the report `scripts/soak`
//! prints, [`SoakReport::problems`] what fails the hour and [`SoakReport::stack_problems`]
//! what fails CI's short soak (the same, but for misses the machine's stalls account for).
//!
//! Memory is compared between the sample at the end of the warm-up
//! ([`SoakOptions::warm_up`]) and the last one taken before the time limit (the shutdown is
//! not part of the steady state); RssAnon (heap and stacks) is the figure a leak moves, VmRSS
//! also counts the executable's pages and the shared-memory pages a process has touched.

use crate::{leftovers, processes_of_run};
use auv_analysis::histogram::LatencyHistogram;
use auv_analysis::{Summary, TimingSummary};
use auv_runtime::monotonic_ns;
use ipc_types::{event_kind, SupervisorEvent, Topic};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read};
use std::os::fd::{AsRawFd, OwnedFd};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

/// A wake-up of the probe this much later than asked for is a stall of the machine, ns: far
/// beyond what a sleeping thread of the highest priority on an idle CPU sees (microseconds),
/// a tenth of the end-to-end deadline of a 50 Hz loop.
pub const STALL_NS: u64 = 1_000_000;
/// The probe's period, ns.
const PROBE_PERIOD_NS: u64 = 1_000_000;
/// The probe's SCHED_FIFO priority: the lowest, so every process of the control loop (which
/// runs at a higher one) preempts it and it never delays a cycle.
const PROBE_PRIORITY: i32 = 1;
/// Stalls kept for the report (an hour of a very bad machine stays well below this).
const MAX_STALLS: usize = 100_000;
/// Deadline misses listed in the report.
const MAX_MISSES: usize = 10_000;
/// How long the run may take to say that its processes have started.
const START_TIMEOUT: Duration = Duration::from_secs(120);
/// How far beyond what the vehicle can fly in the soak the appended leg ends: the NPS AUV II
/// cruises at about 3 m/s, so a leg of 10 m per second of soak is never finished.
const FAR_M_PER_S: f64 = 10.0;

/// What a soak runs and how it watches.
#[derive(Debug, Clone)]
pub struct SoakOptions {
    /// The `auv` executable.
    pub auv: PathBuf,
    /// The launch file the soak's is derived from (`launch/fig17.toml`, [`fig17_launch`]).
    pub launch: PathBuf,
    /// Real time the run lasts (its time limit).
    pub duration: Duration,
    /// Memory at this time after the start is the start-up figure.
    pub warm_up: Duration,
    /// Time between two memory samples.
    pub sample_period: Duration,
    /// The working folder: the launch file goes to `DIR/logs/`, and so does the run's log.
    pub dir: PathBuf,
}

impl SoakOptions {
    /// The soak of `duration` with `auv`, from `launch/fig17.toml`, in `dir`, with a 10 s
    /// warm-up and a sample per second.
    pub fn new(auv: &Path, duration: Duration, dir: &Path) -> SoakOptions {
        SoakOptions {
            auv: auv.to_path_buf(),
            launch: fig17_launch(),
            duration,
            warm_up: Duration::from_secs(10),
            sample_period: Duration::from_secs(1),
            dir: dir.to_path_buf(),
        }
    }
}

/// The repository's `launch/fig17.toml`.
pub fn fig17_launch() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../launch/fig17.toml")
}

/// Why a soak could not be run or read.
#[derive(Debug, thiserror::Error)]
pub enum SoakError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a launch file: {source}", path.display())]
    LaunchSyntax {
        path: PathBuf,
        source: toml::de::Error,
    },
    #[error("{}: {what}", path.display())]
    LaunchShape { path: PathBuf, what: String },
    #[error("starting {}: {source}", auv.display())]
    Spawn {
        auv: PathBuf,
        source: std::io::Error,
    },
    #[error("the run did not say that it started (within {START_TIMEOUT:?}):\n{stdout}{stderr}")]
    NoStart { stdout: String, stderr: String },
    #[error("the run's output has no {what}:\n{stdout}{stderr}")]
    Output {
        what: &'static str,
        stdout: String,
        stderr: String,
    },
    #[error("{}: not the JSON expected: {source}", path.display())]
    Json {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("reading the log: {0}")]
    Log(#[from] auv_logger::LogError),
    #[error("watching the run: {0}")]
    Watch(std::io::Error),
}

/// `fig17`, the text of `launch/fig17.toml` (read from `path`), made a soak of `duration_s`:
/// real time, that time limit, the mission called `fig17_soak`, and after the last waypoint a
/// level leg at its depth, on in the last leg's horizontal direction, `FAR_M_PER_S` m per
/// second of soak long, so the vehicle is still flying it when the time limit comes. The
/// encounter with both obstacles is unchanged.
pub fn soak_launch(path: &Path, fig17: &str, duration_s: f64) -> Result<String, SoakError> {
    let shape = |what: &str| SoakError::LaunchShape {
        path: path.to_path_buf(),
        what: what.to_string(),
    };
    let mut table: toml::Table = fig17.parse().map_err(|source| SoakError::LaunchSyntax {
        path: path.to_path_buf(),
        source,
    })?;
    let mission = table
        .get_mut("mission")
        .and_then(toml::Value::as_table_mut)
        .ok_or_else(|| shape("no [mission] table"))?;
    mission.insert("name".into(), "fig17_soak".into());
    mission.insert("clock".into(), "realtime".into());
    mission.insert("time_limit_s".into(), duration_s.into());
    let waypoints = table
        .get_mut("planner")
        .and_then(toml::Value::as_table_mut)
        .and_then(|p| p.get_mut("waypoints_m"))
        .and_then(toml::Value::as_array_mut)
        .ok_or_else(|| shape("no planner.waypoints_m"))?;
    let point = |v: &toml::Value| -> Option<[f64; 3]> {
        let a = v.as_array()?;
        let c = |i: usize| {
            a.get(i)
                .and_then(|x| x.as_float().or(x.as_integer().map(|n| n as f64)))
        };
        Some([c(0)?, c(1)?, c(2)?])
    };
    let n = waypoints.len();
    let (Some(from), Some(to)) = (
        waypoints.get(n.wrapping_sub(2)).and_then(point),
        waypoints.get(n.wrapping_sub(1)).and_then(point),
    ) else {
        return Err(shape(
            "planner.waypoints_m needs two points of three numbers",
        ));
    };
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    let horizontal = dx.hypot(dy);
    if horizontal <= 0.0 {
        return Err(shape(
            "the last leg of planner.waypoints_m has no horizontal direction",
        ));
    }
    let far = FAR_M_PER_S * duration_s;
    let end = [
        to[0] + dx / horizontal * far,
        to[1] + dy / horizontal * far,
        to[2],
    ];
    waypoints.push(toml::Value::Array(
        end.iter().map(|c| (*c).into()).collect(),
    ));
    toml::to_string(&table).map_err(|e| shape(&format!("cannot be written back: {e}")))
}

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
    fn new(name: String, pid: u32, started_at_s: f64) -> ProcessReport {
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
    fn settle(&mut self, warm_up_s: f64, last_s: f64, period_s: f64) {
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
    fn run_queue_ms_at(&self, at_s: f64) -> Option<f64> {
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
    /// Wake-ups of the probe later than [`STALL_NS`].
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

    fn problems_with(&self, misses: Misses) -> Vec<String> {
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
enum Misses {
    Every,
    NotTheMachines,
}

/// The least mean speed of a mission that runs, m/s.
const MIN_MEAN_SPEED_MPS: f64 = 1.0;
/// `auv run`'s exit code for a run that reached its time limit.
const TIME_LIMIT_EXIT: i32 = 3;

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

impl std::fmt::Display for SoakReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "soak: run {} for {:.0} s of real time ({} cycles, {:.1} s simulated, {:.0} m flown), exit {}",
            self.run_id,
            self.duration_s,
            self.cycles,
            self.sim_time_s,
            self.path_length_m,
            self.exit_code.map_or("by a signal".to_string(), |c| c.to_string())
        )?;
        writeln!(
            f,
            "  memory, kB: at {:.0} s (after the warm-up) and at the last sample before the time limit; \
             CPU wait: the longest wait for a CPU within one second",
            self.warm_up_s
        )?;
        writeln!(
            f,
            "  {:<12} {:>9} {:>9} {:>8}   {:>10} {:>9} {:>8} {:>9} {:>8}   {:>10}",
            "process",
            "RSS start",
            "RSS end",
            "growth",
            "anon start",
            "anon end",
            "growth",
            "per hour",
            "allowed",
            "CPU wait"
        )?;
        let kb = |s: Option<MemorySample>, f: fn(&MemorySample) -> u64| {
            s.map_or("-".to_string(), |s| f(&s).to_string())
        };
        let growth = |g: Option<i64>| g.map_or("-".to_string(), |g| format!("{g:+}"));
        for p in &self.processes {
            let per_hour = p
                .anon_growth_kb()
                .zip(p.start.zip(p.end))
                .map(|(g, (s, e))| {
                    (g as f64 * 3600.0 / (e.at_s - s.at_s).max(1e-9)).round() as i64
                });
            let mut gone = p
                .gone_at_s
                .filter(|t| *t < self.duration_s - 1.0)
                .map_or(String::new(), |t| format!("  gone at {t:.1} s"));
            if p.started_at_s > 0.0 {
                gone = format!("  started again, seen from {:.1} s{gone}", p.started_at_s);
            }
            writeln!(
                f,
                "  {:<12} {:>9} {:>9} {:>8}   {:>10} {:>9} {:>8} {:>9} {:>8}   {:>7.1} ms{gone}",
                p.name,
                kb(p.start, |s| s.vm_rss_kb),
                kb(p.end, |s| s.vm_rss_kb),
                growth(p.rss_growth_kb()),
                kb(p.start, |s| s.rss_anon_kb),
                kb(p.end, |s| s.rss_anon_kb),
                growth(p.anon_growth_kb()),
                growth(per_hour),
                anon_growth_allowed_kb(&p.name, self.chunks),
                p.worst_run_queue_ms,
            )?;
        }
        let stages: Vec<String> = self
            .stage_misses
            .iter()
            .map(|(p, n)| format!("{p} {n}"))
            .collect();
        writeln!(
            f,
            "  deadline misses: {} in all; stages: {}; end to end: {} (p99 {:.0} us, max {:.0} us, deadline {:.0} us)",
            self.total_misses(),
            stages.join(", "),
            self.end_to_end_misses,
            self.end_to_end_p99_us,
            self.end_to_end_max_us,
            self.end_to_end_deadline_us
        )?;
        if !self.restarts.is_empty() {
            writeln!(f, "  restarts: {:?}", self.restarts)?;
        }
        for incident in &self.incidents {
            writeln!(f, "  event {incident}")?;
        }
        writeln!(
            f,
            "  log: {} bytes in {} file(s), {:.0} bytes per minute ({:.1} MB per hour)",
            self.log_bytes,
            self.log_files.len(),
            self.log_bytes_per_minute,
            self.log_bytes_per_minute * 60.0 / 1e6
        )?;
        for log in &self.log_files {
            writeln!(f, "       {}", log.display())?;
        }
        let m = &self.machine;
        let steal: Vec<String> = m
            .steal_ms
            .iter()
            .enumerate()
            .map(|(cpu, ms)| format!("CPU{cpu} {ms:.0} ms"))
            .collect();
        for (c, whose) in std::iter::once((&m.loop_cpu, "the control loop's"))
            .chain(m.logger_cpu.iter().map(|c| (c, "the logger's")))
        {
            writeln!(
                f,
                "  machine: CPU{} ({whose}) woke a {} probe more than {:.0} ms late {} times, worst {:.1} ms",
                c.cpu,
                if c.fifo { "SCHED_FIFO" } else { "normal-priority" },
                STALL_NS as f64 / 1e6,
                c.stalls,
                c.worst_stall_ms,
            )?;
        }
        writeln!(f, "  machine: steal {}", steal.join(", "))?;
        if !self.misses.is_empty() {
            writeln!(
                f,
                "  misses the machine explains (the CPU stalled longer than the cycle could spare, the logger kept waiting for one): {} of {}",
                self.misses.iter().filter(|m| m.machine_stalled).count(),
                self.misses.len()
            )?;
        }
        const LISTED: usize = 20;
        for miss in self.misses.iter().take(LISTED) {
            let mut why = Vec::new();
            if let Some(ms) = miss.loop_cpu_stall_ms {
                let slack = miss
                    .slack_ms
                    .map_or(String::new(), |s| format!(" (slack {s:.1} ms)"));
                why.push(format!("CPU{} stalled {ms:.1} ms{slack}", m.loop_cpu.cpu));
            }
            if let (Some(ms), Some(c)) = (miss.logger_cpu_stall_ms, &m.logger_cpu) {
                why.push(format!("CPU{} stalled {ms:.1} ms", c.cpu));
            }
            if let Some(ms) = miss.logger_run_queue_ms {
                why.push(format!("logger waited {ms:.0} ms for a CPU that second"));
            }
            if why.is_empty() {
                why.push("no stall of the machine seen".into());
            }
            writeln!(f, "  miss  {}  [{}]", miss.text, why.join("; "))?;
        }
        if self.misses.len() > LISTED {
            writeln!(f, "  ... and {} more misses", self.misses.len() - LISTED)?;
        }
        if !self.leftover_files.is_empty() || !self.leftover_processes.is_empty() {
            writeln!(
                f,
                "  left behind: files {:?}, processes {:?}",
                self.leftover_files, self.leftover_processes
            )?;
        }
        writeln!(f, "  timing report {}", self.timing_report.display())
    }
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, SoakError> {
    let text = std::fs::read_to_string(path).map_err(|source| SoakError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| SoakError::Json {
        path: path.to_path_buf(),
        source,
    })
}

/// A stall of the probe's CPU: it woke `late_ns` after it asked, at `woke_ns` (CLOCK_MONOTONIC).
#[derive(Debug, Clone, Copy)]
struct Stall {
    woke_ns: u64,
    late_ns: u64,
}

struct ProbeResult {
    fifo: bool,
    stalls: Vec<Stall>,
    count: usize,
    worst_ns: u64,
}

impl ProbeResult {
    fn report(&self, cpu: usize) -> CpuReport {
        CpuReport {
            cpu,
            fifo: self.fifo,
            stalls: self.count,
            worst_stall_ms: self.worst_ns as f64 / 1e6,
        }
    }
}

/// A thread on one CPU that wakes at every millisecond and notes how late it woke.
struct Probe {
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<ProbeResult>,
}

impl Probe {
    fn start(cpu: usize) -> Probe {
        let stop = Arc::new(AtomicBool::new(false));
        let stopping = Arc::clone(&stop);
        let thread = std::thread::spawn(move || {
            // SAFETY: a zeroed cpu_set_t is empty; CPU_SET and sched_setaffinity on the
            // calling thread (0) with its size; sched_setscheduler on the calling thread.
            let fifo = unsafe {
                let mut set: libc::cpu_set_t = std::mem::zeroed();
                libc::CPU_SET(cpu, &mut set);
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
                let param = libc::sched_param {
                    sched_priority: PROBE_PRIORITY,
                };
                libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) == 0
            };
            let mut result = ProbeResult {
                fifo,
                stalls: Vec::new(),
                count: 0,
                worst_ns: 0,
            };
            let mut next = monotonic_ns();
            while !stopping.load(Ordering::Relaxed) {
                next += PROBE_PERIOD_NS;
                let at = libc::timespec {
                    tv_sec: (next / 1_000_000_000) as libc::time_t,
                    tv_nsec: (next % 1_000_000_000) as libc::c_long,
                };
                // SAFETY: an absolute sleep on CLOCK_MONOTONIC with a valid timespec.
                unsafe {
                    libc::clock_nanosleep(
                        libc::CLOCK_MONOTONIC,
                        libc::TIMER_ABSTIME,
                        &at,
                        std::ptr::null_mut(),
                    )
                };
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

    fn finish(self) -> ProbeResult {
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
fn steal_ms() -> Vec<f64> {
    // SAFETY: sysconf takes a name and returns a number.
    let ticks_per_s = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as f64;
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
fn cpu_of(pid: u32) -> Option<usize> {
    // SAFETY: a zeroed cpu_set_t is valid; sched_getaffinity fills it for `pid`; CPU_ISSET
    // reads it.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(
            pid as libc::pid_t,
            std::mem::size_of::<libc::cpu_set_t>(),
            &mut set,
        ) != 0
        {
            return None;
        }
        (0..libc::CPU_SETSIZE as usize).find(|c| libc::CPU_ISSET(*c, &set))
    }
}

/// VmRSS, RssAnon and the run-queue time of `pid`, or `None` once it is gone.
fn read_process(pid: u32, at_s: f64) -> Option<MemorySample> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let field = |name: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.split_whitespace().next())
            .and_then(|v| v.parse::<u64>().ok())
    };
    // The main thread's: the one that does the process's work (a sum over threads could
    // exceed the wall time).
    let run_queue_ns = std::fs::read_to_string(format!("/proc/{pid}/task/{pid}/schedstat"))
        .ok()
        .and_then(|s| s.split_whitespace().nth(1)?.parse().ok())
        .unwrap_or(0);
    Some(MemorySample {
        at_s,
        vm_rss_kb: field("VmRSS:")?,
        rss_anon_kb: field("RssAnon:")?,
        run_queue_ns,
    })
}

/// `auv: run RUN started: logger PID, plant PID, ...` as the run id and (name, pid).
fn parse_started(line: &str) -> Option<(String, Vec<(String, u32)>)> {
    let rest = line.strip_prefix("auv: run ")?;
    let (run_id, list) = rest.split_once(" started: ")?;
    let pids = list
        .split(", ")
        .map(|entry| {
            let (name, pid) = entry.trim().rsplit_once(' ')?;
            Some((name.to_string(), pid.parse().ok()?))
        })
        .collect::<Option<Vec<_>>>()?;
    Some((run_id.to_string(), pids))
}

/// The process of run `run_id` that plays `name` (its command name is `auv-NAME`), other than
/// those in `known`.
fn child_of_run(run_id: &str, name: &str, known: &[u32]) -> Option<u32> {
    let needle = format!("--run-id\0{run_id}\0");
    let comm = format!("auv-{name}");
    std::fs::read_dir("/proc")
        .ok()?
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|pid| !known.contains(pid))
        .find(|pid| {
            std::fs::read_to_string(format!("/proc/{pid}/comm")).is_ok_and(|c| c.trim() == comm)
                && std::fs::read(format!("/proc/{pid}/cmdline"))
                    .is_ok_and(|c| String::from_utf8_lossy(&c).contains(&needle))
        })
}

/// Sleeps until `fd` is readable (true) or `timeout` has passed (false).
fn readable_within(fd: &OwnedFd, timeout: Duration) -> std::io::Result<bool> {
    let mut pfd = libc::pollfd {
        fd: fd.as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    let ms = timeout.as_millis().min(i32::MAX as u128) as i32;
    // SAFETY: one valid pollfd.
    match unsafe { libc::poll(&mut pfd, 1, ms) } {
        r if r < 0 => {
            let e = std::io::Error::last_os_error();
            if e.kind() == std::io::ErrorKind::Interrupted {
                Ok(false)
            } else {
                Err(e)
            }
        }
        r => Ok(r > 0),
    }
}

/// The path after `  LABEL  ` on a line of the run's summary, relative to `dir`.
fn paths_after(stdout: &str, label: &str, dir: &Path) -> Vec<PathBuf> {
    stdout
        .lines()
        .filter_map(|l| l.trim().strip_prefix(label))
        .filter(|rest| rest.starts_with(' '))
        .map(|p| dir.join(p.trim()))
        .collect()
}

/// Samples every process in `processes` once per sample period from `origin` on, until
/// `ended` (the supervisor's pidfd) is readable; a child of run `run_id` that is gone and
/// started again is added and watched from then on.
fn watch(
    processes: &mut Vec<ProcessReport>,
    run_id: &str,
    supervisor: u32,
    ended: &OwnedFd,
    origin: Instant,
    options: &SoakOptions,
) -> std::io::Result<()> {
    let mut tick = 0u32;
    loop {
        let at_s = origin.elapsed().as_secs_f64();
        for p in processes.iter_mut().filter(|p| p.gone_at_s.is_none()) {
            match read_process(p.pid, at_s) {
                Some(sample) => p.samples.push(sample),
                None => p.gone_at_s = Some(at_s),
            }
        }
        let missing: Vec<String> = processes
            .iter()
            .filter(|p| p.gone_at_s.is_some() && p.pid != supervisor)
            .filter(|p| {
                !processes
                    .iter()
                    .any(|q| q.name == p.name && q.gone_at_s.is_none())
            })
            .map(|p| p.name.clone())
            .collect();
        for name in missing {
            let known: Vec<u32> = processes.iter().map(|p| p.pid).collect();
            if let Some(pid) = child_of_run(run_id, &name, &known) {
                let mut again = ProcessReport::new(name, pid, at_s);
                again.samples.extend(read_process(pid, at_s));
                processes.push(again);
            }
        }
        tick += 1;
        let next = origin + options.sample_period * tick;
        if readable_within(ended, next.saturating_duration_since(Instant::now()))? {
            return Ok(());
        }
    }
}

/// What the run's log files hold for the report.
struct Logs {
    bytes: u64,
    chunks: u64,
    /// The supervisor's events, each once, in the order they were published.
    events: Vec<auv_logger::LoggedMessage>,
}

/// The size of every log file, its chunks, and the supervisor's events (a restarted logger
/// begins its file with the newest sample of every topic, so an event may be in two files).
fn read_logs(files: &[PathBuf]) -> Result<Logs, SoakError> {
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
fn worst_stall_ms(stalls: &[Stall], from: u64, to: u64) -> Option<f64> {
    overlapping(stalls, from, to).reduce(f64::max)
}

/// The stalls among `stalls` overlapping `from..to` (CLOCK_MONOTONIC ns), added up, ms.
fn total_stall_ms(stalls: &[Stall], from: u64, to: u64) -> Option<f64> {
    overlapping(stalls, from, to).reduce(|a, b| a + b)
}

fn overlapping(stalls: &[Stall], from: u64, to: u64) -> impl Iterator<Item = f64> + '_ {
    stalls
        .iter()
        .filter(move |s| s.woke_ns >= from && s.woke_ns - s.late_ns <= to)
        .map(|s| s.late_ns as f64 / 1e6)
}

/// What a cycle can spare before it misses, µs: each budget less the run's median of what it
/// measures, from the timing report.
#[derive(Debug, Clone, Default)]
struct Slacks {
    end_to_end_us: f64,
    stage_us: BTreeMap<String, f64>,
}

impl Slacks {
    fn of(timing: &TimingSummary) -> Slacks {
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
    fn of_miss(&self, process: &str, text: &str) -> Option<f64> {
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
fn misses_of(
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

/// Runs the soak `options` describe and reports what it measured (see the module's text).
pub fn run_soak(options: &SoakOptions) -> Result<SoakReport, SoakError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SoakError::Io { path, source }
    };
    let fig17 = std::fs::read_to_string(&options.launch).map_err(io(&options.launch))?;
    let duration_s = options.duration.as_secs_f64();
    let text = soak_launch(&options.launch, &fig17, duration_s)?;
    let logs = options.dir.join("logs");
    std::fs::create_dir_all(&logs).map_err(io(&logs))?;
    let launch = logs.join(format!("fig17_soak_{}s.toml", options.duration.as_secs()));
    std::fs::write(&launch, &text).map_err(io(&launch))?;

    let mut child = Command::new(&options.auv)
        .arg("run")
        .arg(&launch)
        .current_dir(&options.dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|source| SoakError::Spawn {
            auv: options.auv.clone(),
            source,
        })?;
    let supervisor = child.id();
    let ended = match auv_os::pidfd_open(supervisor) {
        Ok(fd) => fd,
        Err(e) => {
            let _ = child.kill();
            let _ = child.wait();
            return Err(SoakError::Watch(e));
        }
    };
    let (lines_tx, lines) = mpsc::channel::<String>();
    let stdout_pipe = child.stdout.take();
    let stdout_thread = std::thread::spawn(move || {
        if let Some(out) = stdout_pipe {
            for line in BufReader::new(out).lines().map_while(Result::ok) {
                if lines_tx.send(line).is_err() {
                    break;
                }
            }
        }
    });
    let stderr_pipe = child.stderr.take();
    let stderr_thread = std::thread::spawn(move || {
        let mut text = String::new();
        if let Some(mut err) = stderr_pipe {
            let _ = err.read_to_string(&mut text);
        }
        text
    });
    let mut stdout = String::new();
    let finish_output = |child: &mut std::process::Child, stdout: &mut String| {
        let status = child.wait();
        for line in lines.iter() {
            stdout.push_str(&line);
            stdout.push('\n');
        }
        let _ = stdout_thread.join();
        let stderr = stderr_thread.join().unwrap_or_default();
        (status, stderr)
    };

    // The processes, from the line the supervisor prints once every child has joined.
    let start_by = Instant::now() + START_TIMEOUT;
    let started = loop {
        let left = start_by.saturating_duration_since(Instant::now());
        match lines.recv_timeout(left) {
            Ok(line) => {
                stdout.push_str(&line);
                stdout.push('\n');
                if let Some(started) = parse_started(&line) {
                    break Some(started);
                }
            }
            Err(_) => break None,
        }
    };
    let Some((run_id, children)) = started else {
        // SIGTERM: the supervisor stops what it started and removes the run's files.
        crate::terminate(supervisor);
        let (_, stderr) = finish_output(&mut child, &mut stdout);
        return Err(SoakError::NoStart { stdout, stderr });
    };
    let origin = Instant::now();
    let cpu_of_child = |name: &str| {
        children
            .iter()
            .find(|(n, _)| n == name)
            .and_then(|(_, pid)| cpu_of(*pid))
    };
    let loop_cpu = cpu_of_child("plant").unwrap_or(0);
    let logger_cpu = cpu_of_child("logger").filter(|c| *c != loop_cpu);
    let steal_before = steal_ms();
    let probe = Probe::start(loop_cpu);
    let logger_probe = logger_cpu.map(Probe::start);
    let mut processes: Vec<ProcessReport> = std::iter::once(("supervisor".to_string(), supervisor))
        .chain(children)
        .map(|(name, pid)| ProcessReport::new(name, pid, 0.0))
        .collect();
    let watched = watch(&mut processes, &run_id, supervisor, &ended, origin, options);
    let probe_result = probe.finish();
    let logger_probe_result = logger_probe.map(Probe::finish);
    let steal_after = steal_ms();
    if let Err(e) = watched {
        crate::terminate(supervisor);
        let _ = finish_output(&mut child, &mut stdout);
        return Err(SoakError::Watch(e));
    }
    let (status, stderr) = finish_output(&mut child, &mut stdout);
    let status = status.map_err(SoakError::Watch)?;
    let wall_s = origin.elapsed().as_secs_f64();

    // Start-up is the end of the warm-up; the end the last sample a period clear of the time
    // limit, before the supervisor stops its children.
    let warm_up_s = options.warm_up.as_secs_f64();
    let period_s = options.sample_period.as_secs_f64();
    for p in &mut processes {
        p.settle(warm_up_s, duration_s - 2.0 * period_s, period_s);
    }

    let output_error = |what: &'static str| SoakError::Output {
        what,
        stdout: stdout.clone(),
        stderr: stderr.clone(),
    };
    let log_files = paths_after(&stdout, "log", &options.dir);
    let timing_path = paths_after(&stdout, "timing report", &options.dir)
        .pop()
        .ok_or_else(|| output_error("timing report line"))?;
    let summary_path = paths_after(&stdout, "summary", &options.dir)
        .pop()
        .ok_or_else(|| output_error("summary line"))?;
    let timing: TimingSummary = read_json(&timing_path)?;
    let summary: Summary = read_json(&summary_path)?;
    let logs = read_logs(&log_files)?;
    let origin_ns = monotonic_ns().saturating_sub(origin.elapsed().as_nanos() as u64);
    let misses = misses_of(
        &logs.events,
        &probe_result.stalls,
        logger_probe_result.as_ref().map_or(&[], |r| &r.stalls),
        &processes,
        &Slacks::of(&timing),
        timing.period_us,
        origin_ns,
    );

    let stage_misses = timing
        .stages
        .iter()
        .map(|s| (s.process.name().to_string(), s.misses))
        .collect();
    let steal = steal_after
        .iter()
        .zip(steal_before.iter().chain(std::iter::repeat(&0.0)))
        .map(|(after, before)| after - before)
        .collect();
    Ok(SoakReport {
        leftover_files: leftovers(&run_id),
        leftover_processes: processes_of_run(&run_id),
        run_id,
        exit_code: status.code(),
        duration_s,
        warm_up_s,
        wall_s,
        cycles: summary.cycles,
        sim_time_s: summary.sim_time_s,
        path_length_m: summary.path_length_m,
        rate_hz: 1e6 / timing.period_us,
        stage_misses,
        end_to_end_misses: timing.end_to_end_misses,
        end_to_end_p99_us: timing.end_to_end.p99_us,
        end_to_end_max_us: timing.end_to_end.max_us,
        end_to_end_deadline_us: timing.end_to_end_deadline_us,
        restarts: timing
            .restarts
            .iter()
            .map(|(process, count)| (process.name().to_string(), *count))
            .collect(),
        incidents: stdout
            .lines()
            .filter_map(|l| l.trim().strip_prefix("event"))
            .map(|e| e.trim().to_string())
            .filter(|e| !e.ends_with("time limit reached"))
            .collect(),
        processes,
        log_bytes_per_minute: logs.bytes as f64 / (duration_s / 60.0).max(1e-9),
        log_files,
        log_bytes: logs.bytes,
        chunks: logs.chunks,
        timing_report: timing_path,
        misses,
        machine: MachineReport {
            loop_cpu: probe_result.report(loop_cpu),
            logger_cpu: logger_cpu
                .zip(logger_probe_result)
                .map(|(c, r)| r.report(c)),
            steal_ms: steal,
        },
        stdout,
        stderr,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_soak_launch_is_fig17_in_real_time_with_a_leg_beyond_reach() {
        let path = fig17_launch();
        let fig17 = std::fs::read_to_string(&path).expect("fig17.toml");
        let text = soak_launch(&path, &fig17, 120.0).expect("derived");
        let table: toml::Table = text.parse().expect("TOML");
        assert_eq!(table["mission"]["clock"].as_str(), Some("realtime"));
        assert_eq!(table["mission"]["time_limit_s"].as_float(), Some(120.0));
        let waypoints = table["planner"]["waypoints_m"]
            .as_array()
            .expect("waypoints");
        assert_eq!(waypoints.len(), 3);
        // On from (500, -500, 500) along (1, -1, 0), 10 m per second of soak.
        let last: Vec<f64> = waypoints[2]
            .as_array()
            .expect("point")
            .iter()
            .map(|v| v.as_float().expect("number"))
            .collect();
        let d = 1200.0 / 2f64.sqrt();
        assert!((last[0] - (500.0 + d)).abs() < 1e-9, "{last:?}");
        assert!((last[1] - (-500.0 - d)).abs() < 1e-9, "{last:?}");
        assert_eq!(last[2], 500.0);
        // Everything else is Fig. 17's.
        let original: toml::Table = fig17.parse().expect("TOML");
        assert_eq!(table["obstacles"], original["obstacles"]);
        assert_eq!(
            table["planner"]["algorithm"],
            original["planner"]["algorithm"]
        );
    }

    fn event(kind: u32, process: u32, cycle: u64, publish_ns: u64) -> auv_logger::LoggedMessage {
        auv_logger::LoggedMessage {
            topic: "auv/supervisor_event".into(),
            sequence: 0,
            log_time_ns: 0,
            publish_time_ns: 0,
            json: serde_json::json!({
                "header": { "cycle": cycle, "publish_ns": publish_ns.to_string() },
                "kind": kind,
                "process": process,
                "text": format!("cycle {cycle}"),
            }),
        }
    }

    fn sample(at_s: f64, anon: u64, run_queue_ms: u64) -> MemorySample {
        MemorySample {
            at_s,
            vm_rss_kb: anon + 10_000,
            rss_anon_kb: anon,
            run_queue_ns: run_queue_ms * 1_000_000,
        }
    }

    /// The slacks of [`check_stall`]'s run: end to end 9 ms, the plant 4 ms, the sonar 1.9 ms.
    fn slacks() -> Slacks {
        Slacks {
            end_to_end_us: 9_000.0,
            stage_us: [
                ("plant".to_string(), 4_000.0),
                ("sonar".to_string(), 1_900.0),
            ]
            .into_iter()
            .collect(),
        }
    }

    /// Each miss is paired with the stalls of its own cycle (period 20 ms, run started at 1 s
    /// of CLOCK_MONOTONIC): (miss process, cycle, supervisor text) and (stalls as (woke, late)
    /// in ms) give the stall found (added up, ms) and whether it explains the miss.
    fn check_stall(
        miss: (ipc_types::ProcessKind, u64, &str),
        stalls: &[(u64, u64)],
        found: Option<f64>,
        explained: bool,
    ) {
        let ms = 1_000_000;
        let events = [
            event(event_kind::RUN_STARTED, 0, 0, 1_000 * ms),
            event(event_kind::DEADLINE_MISS, miss.0 as u32, miss.1, 1_300 * ms),
        ];
        let mut events = events;
        events[1].json["text"] = serde_json::Value::from(miss.2);
        let stalls: Vec<Stall> = stalls
            .iter()
            .map(|(woke, late)| Stall {
                woke_ns: woke * ms,
                late_ns: late * ms,
            })
            .collect();
        let misses = misses_of(&events, &stalls, &[], &[], &slacks(), 20_000.0, 0);
        assert_eq!(misses.len(), 1);
        assert_eq!(misses[0].loop_cpu_stall_ms, found, "{miss:?} {stalls:?}");
        assert_eq!(misses[0].machine_stalled, explained, "{miss:?} {stalls:?}");
    }

    #[test]
    fn a_miss_is_paired_with_the_stalls_of_its_cycle_against_its_slack() {
        use ipc_types::ProcessKind::{Plant, Sonar};
        let stage = "cycle 10: plant budget missed: 6000.0 us > 5000.0 us";
        let late = "cycle 10: plant end-to-end deadline missed: 12000.0 us > 10000.0 us";
        let missing = "cycle 10: no fin command within the end-to-end deadline of 10000.0 us; \
                       the plant held the last good one";
        // Cycle 10 runs from 1200 ms; it must be done by 1240 ms.
        check_stall((Plant, 10, stage), &[(1215, 14)], Some(14.0), true);
        check_stall(
            (Sonar, 10, stage),
            &[(1190, 3), (1230, 25), (1236, 2)],
            Some(27.0),
            true,
        );
        // A stall that ended before the cycle began, or began after it ended, is not its.
        check_stall((Plant, 10, stage), &[(1199, 30), (1260, 15)], None, false);
        check_stall((Plant, 10, stage), &[], None, false);
        // Shorter than the slack: the stall alone did not make the cycle miss.
        check_stall((Plant, 10, stage), &[(1215, 3)], Some(3.0), false);
        check_stall((Plant, 10, late), &[(1215, 5), (1225, 3)], Some(8.0), false);
        // Two stalls that together exceed the slack do.
        check_stall(
            (Plant, 10, missing),
            &[(1215, 5), (1225, 4)],
            Some(9.0),
            true,
        );
    }

    #[test]
    fn a_logger_miss_is_paired_with_a_stall_of_its_own_cpu_until_it_was_reported() {
        let ms = 1_000_000;
        let events = [
            event(event_kind::RUN_STARTED, 0, 0, 1_000 * ms),
            // Cycle 10 (from 1200 ms), reported at 1900 ms.
            event(
                event_kind::DEADLINE_MISS,
                ipc_types::ProcessKind::Logger as u32,
                10,
                1_900 * ms,
            ),
        ];
        let stall = |woke: u64, late: u64| Stall {
            woke_ns: woke * ms,
            late_ns: late * ms,
        };
        let loop_stalls = [stall(1_215, 4)];
        let misses = misses_of(
            &events,
            &loop_stalls,
            &[stall(1_800, 400)],
            &[],
            &Slacks::default(),
            20_000.0,
            0,
        );
        assert_eq!(misses[0].logger_cpu_stall_ms, Some(400.0));
        assert!(misses[0].machine_stalled);
        // A stall of a few milliseconds does not explain a logger's miss.
        let misses = misses_of(
            &events,
            &loop_stalls,
            &[stall(1_800, 3)],
            &[],
            &Slacks::default(),
            20_000.0,
            0,
        );
        assert!(!misses[0].machine_stalled);
    }

    #[test]
    fn memory_is_compared_from_the_warm_up_to_the_last_sample_before_the_end() {
        let mut p = ProcessReport::new("logger".into(), 1, 0.0);
        p.samples = vec![
            sample(0.0, 100, 0),
            sample(5.0, 180, 0),
            sample(10.0, 200, 10),
            sample(11.0, 260, 30),
            sample(12.0, 210, 30),
            sample(58.0, 220, 30),
            sample(60.0, 900, 530),
        ];
        p.settle(10.0, 58.0, 1.0);
        assert_eq!(p.start.map(|s| s.at_s), Some(10.0));
        assert_eq!(p.end.map(|s| s.at_s), Some(58.0));
        assert_eq!(p.anon_growth_kb(), Some(20));
        assert_eq!(p.peak_anon_kb, 260);
        // 500 ms of waiting over two periods at the end: 250 ms per period.
        assert_eq!(p.worst_run_queue_ms, 250.0);
        assert_eq!(p.run_queue_ms_at(11.0), Some(20.0));
        // Before the first sample, the first interval; after the last, nothing measured.
        let mut early = ProcessReport::new("logger".into(), 3, 0.0);
        early.samples = vec![sample(1.0, 100, 4), sample(2.0, 100, 9)];
        assert_eq!(early.run_queue_ms_at(0.5), Some(5.0));
        assert_eq!(early.run_queue_ms_at(2.5), None);
        // A process started again is warmed up from when it was first seen.
        let mut again = ProcessReport::new("logger".into(), 2, 5.0);
        again.samples = p.samples.clone();
        again.settle(10.0, 58.0, 1.0);
        assert_eq!(again.start.map(|s| s.at_s), Some(58.0));
    }

    #[test]
    fn the_started_line_gives_the_processes() {
        assert_eq!(
            parse_started("auv: run 12-ab started: logger 14, plant 16"),
            Some((
                "12-ab".to_string(),
                vec![("logger".to_string(), 14), ("plant".to_string(), 16)]
            ))
        );
        assert_eq!(parse_started("auv: running fig17"), None);
    }
}
