//! `auv-bench`: the benchmark suite behind `auv bench`. [`run_suite`] measures, in one run on
//! one machine, the transport floor ([`floor`]: raw iceoryx2 ping-pong busy-polled and
//! event-driven, on one core and across cores, and a Unix domain socket), the stack itself
//! ([`stack`]: `auv run` in real time at 50 Hz and 1 kHz, in lockstep, its start-up time and
//! each process's memory), and the pieces inside one process ([`micro`]: a planner step, the
//! logger's write path, and [`inprocess`], the whole control loop without IPC). The result is a
//! [`BenchReport`]: rows of measurements, and every target of the project with whether it is
//! met; `Display` prints it as a table and it serialises to JSON.

pub mod floor;
pub mod inprocess;
pub mod micro;
pub mod stack;

use auv_analysis::timing::Distribution;
use auv_launch::LaunchFile;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Silence after which the 1 kHz run counts a process as hung, s: longer than the longest
/// stall a shared host has been seen to impose on these machines (about 70 ms).
const HANG_AT_1KHZ_S: f64 = 0.2;

/// One measured line of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    pub group: &'static str,
    pub name: String,
    /// A latency distribution, µs, when the row is one.
    pub latency: Option<Distribution>,
    /// A single value (a rate, a ratio, a size) in `unit`.
    pub value: Option<f64>,
    pub unit: &'static str,
    /// Deadline misses, where the row has a deadline.
    pub misses: Option<u64>,
}

/// A target of the project and how the measurement compares.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Target {
    pub name: String,
    pub measured: f64,
    pub unit: &'static str,
    /// `true`: the measurement must be at least `bound`; `false`: at most.
    pub at_least: bool,
    pub bound: f64,
    pub met: bool,
}

impl Target {
    fn new(name: &str, measured: f64, unit: &'static str, at_least: bool, bound: f64) -> Target {
        let met = measured.is_finite()
            && if at_least {
                measured >= bound
            } else {
                measured <= bound
            };
        Target {
            name: name.to_string(),
            measured,
            unit,
            at_least,
            bound,
            met,
        }
    }
}

/// Everything one `auv bench` measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchReport {
    /// The machine: CPU model, CPU count, kernel, and whether SCHED_FIFO and idle polling are
    /// permitted (what a real-time run's automatic placement uses).
    pub machine: String,
    pub quick: bool,
    pub rows: Vec<Row>,
    pub targets: Vec<Target>,
}

/// How long each measurement runs.
#[derive(Debug, Clone)]
pub struct SuiteOptions {
    /// The scenario of the stack measurements (the Fig. 17 launch file).
    pub scenario: PathBuf,
    /// The `auv` executable (peers and runs are started from it).
    pub exe: PathBuf,
    /// Scratch folder for launch files and logs.
    pub scratch: PathBuf,
    /// Seconds of real time at 50 Hz.
    pub realtime_50hz_s: f64,
    /// Seconds of real time at 1 kHz.
    pub realtime_1khz_s: f64,
    /// Round trips of each floor measurement.
    pub floor_rounds: usize,
    /// Batches of the planner measurement.
    pub planner_batches: usize,
    /// Cycles written by the logger measurement.
    pub logger_cycles: u64,
    /// Lockstep runs of the whole scenario, with the stack and without IPC (the median counts).
    pub lockstep_runs: usize,
    pub quick: bool,
}

impl SuiteOptions {
    /// The full suite: the durations the targets are stated for.
    pub fn full(exe: PathBuf, scenario: PathBuf, scratch: PathBuf) -> SuiteOptions {
        SuiteOptions {
            scenario,
            exe,
            scratch,
            realtime_50hz_s: 60.0,
            realtime_1khz_s: 60.0,
            floor_rounds: 20_000,
            planner_batches: 2_000,
            logger_cycles: 50_000,
            lockstep_runs: 5,
            quick: false,
        }
    }

    /// A few seconds of everything: proves the suite works, measures little.
    pub fn quick(exe: PathBuf, scenario: PathBuf, scratch: PathBuf) -> SuiteOptions {
        SuiteOptions {
            realtime_50hz_s: 1.0,
            realtime_1khz_s: 1.0,
            floor_rounds: 500,
            planner_batches: 20,
            logger_cycles: 500,
            lockstep_runs: 1,
            quick: true,
            ..SuiteOptions::full(exe, scenario, scratch)
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error("floor: {0}")]
    Floor(#[from] floor::FloorError),
    #[error("stack: {0}")]
    Stack(#[from] stack::StackError),
    #[error("in process: {0}")]
    InProcess(#[from] inprocess::InProcessError),
    #[error("{0}")]
    Other(String),
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines().find_map(|l| {
                l.strip_prefix("model name")
                    .map(|r| r.trim_start_matches([' ', '\t', ':']).to_string())
            })
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease")
        .map(|k| k.trim().to_string())
        .unwrap_or_default();
    // What the automatic placement of a real-time run can use here.
    let may = |yes: bool| if yes { "permitted" } else { "refused" };
    format!(
        "{cpu}, {} CPUs, Linux {kernel}; SCHED_FIFO {}, idle polling {}",
        auv_runtime::available_cpus(),
        may(auv_runtime::fifo_permitted()),
        may(auv_runtime::WakeLatencyBound::hold(0).is_ok()),
    )
}

fn latency_row(
    group: &'static str,
    name: impl Into<String>,
    d: Distribution,
    misses: Option<u64>,
) -> Row {
    Row {
        group,
        name: name.into(),
        latency: Some(d),
        value: None,
        unit: "us",
        misses,
    }
}

fn value_row(group: &'static str, name: impl Into<String>, value: f64, unit: &'static str) -> Row {
    Row {
        group,
        name: name.into(),
        latency: None,
        value: Some(value),
        unit,
        misses: None,
    }
}

/// Rows of a real-time run: end to end, then each hop.
fn realtime_rows(rows: &mut Vec<Row>, label: &str, run: &stack::StackRun) {
    rows.push(latency_row(
        "stack",
        format!("{label}: end to end (nav -> fins at plant)"),
        run.timing.end_to_end,
        Some(run.timing.end_to_end_misses),
    ));
    for stage in &run.timing.stages {
        rows.push(latency_row(
            "stack",
            format!("{label}: hop into {}", stage.process.name()),
            stage.transport,
            None,
        ));
    }
}

/// The resident memory of each process of a run started as `how`; returns the largest, MB.
fn memory_rows(rows: &mut Vec<Row>, how: &str, run: &stack::StackRun) -> f64 {
    let mut largest = 0.0f64;
    for (name, m) in &run.memory {
        rows.push(value_row(
            "memory",
            format!(
                "{how}: {name} resident (anon {} kB, shared {} kB)",
                m.anon_kb, m.shmem_kb
            ),
            m.rss_kb as f64 / 1024.0,
            "MB",
        ));
        largest = largest.max(m.rss_kb as f64 / 1024.0);
    }
    largest
}

/// Context switches per cycle of each process of a run: how often it slept and was woken
/// (voluntary) or was preempted.
fn switch_rows(rows: &mut Vec<Row>, label: &str, run: &stack::StackRun) {
    let cycles = run.timing.end_to_end.samples.max(1) as f64;
    for (name, m) in &run.memory {
        rows.push(value_row(
            "switches",
            format!(
                "{label}: {name} (preempted {:.2})",
                m.involuntary_switches as f64 / cycles
            ),
            m.voluntary_switches as f64 / cycles,
            "wake-ups/cycle",
        ));
    }
}

/// Runs every measurement; `progress` hears what is being measured.
pub fn run_suite(
    options: &SuiteOptions,
    mut progress: impl FnMut(&str),
) -> Result<BenchReport, BenchError> {
    std::fs::create_dir_all(&options.scratch)
        .map_err(|e| BenchError::Other(format!("{}: {e}", options.scratch.display())))?;
    let launch =
        LaunchFile::load(&options.scenario).map_err(|e| BenchError::Other(e.to_string()))?;
    let mut rows = Vec::new();
    let mut targets = Vec::new();

    use floor::Transport;
    for transport in [
        Transport::IceoryxPoll,
        Transport::IceoryxEvent,
        Transport::UnixSocket,
    ] {
        for same_core in [true, false] {
            let place = if same_core {
                "same core"
            } else {
                "across cores"
            };
            progress(&format!("floor: {} ({place})", transport.name()));
            let d = floor::measure(&options.exe, transport, same_core, options.floor_rounds)?;
            rows.push(latency_row(
                "floor",
                format!("{} one-way, {place}", transport.name()),
                d,
                None,
            ));
        }
    }

    let logs = options.scratch.join("logs");
    let derived = |name: &str, variant: &stack::Variant| -> Result<PathBuf, BenchError> {
        let path = options.scratch.join(format!("{name}.toml"));
        stack::derive_launch(&options.scenario, variant, &logs, &path)?;
        Ok(path)
    };

    progress("stack: real time at 50 Hz");
    let rt50_variant = stack::Variant {
        realtime: true,
        rate_hz: Some(50.0),
        time_limit_s: Some(options.realtime_50hz_s),
        end_to_end_s: None,
        hang_periods: None,
    };
    let auv = stack::Starter::Auv(options.exe.clone());
    let rt50 = stack::run(&auv, &derived("realtime-50hz", &rt50_variant)?)?;
    realtime_rows(&mut rows, "50 Hz", &rt50);
    switch_rows(&mut rows, "50 Hz", &rt50);
    let rt50_p99 = rt50.timing.end_to_end.p99_us;
    targets.push(Target::new(
        "50 Hz end-to-end p99",
        rt50_p99,
        "us",
        false,
        100.0,
    ));

    progress("stack: real time at 1 kHz");
    let rt1k = stack::run(
        &auv,
        &derived(
            "realtime-1khz",
            &stack::Variant {
                realtime: true,
                rate_hz: Some(1000.0),
                time_limit_s: Some(options.realtime_1khz_s),
                end_to_end_s: Some(1e-3),
                // The default 10 periods are 10 ms at 1 kHz, shorter than the stalls a shared
                // host imposes (up to about 70 ms): a healthy process stalled that long would
                // be killed as hung, and after its restarts the run aborts. This run measures
                // deadline misses, not hang recovery, so silence counts as a hang only after
                // `HANG_AT_1KHZ_S`.
                hang_periods: Some((HANG_AT_1KHZ_S * 1000.0) as u32),
            },
        )?,
    )?;
    realtime_rows(&mut rows, "1 kHz", &rt1k);
    let misses_1k = rt1k.timing.end_to_end_misses as f64;
    targets.push(Target::new(
        &format!(
            "1 kHz deadline misses at 1 ms over {} s",
            options.realtime_1khz_s
        ),
        misses_1k,
        "misses",
        false,
        0.0,
    ));

    // Single lockstep runs vary by a third from one to the next on a shared machine: the
    // median of several, for the stack and for the loop without IPC alike.
    let lockstep_launch = derived(
        "lockstep",
        &stack::Variant {
            realtime: false,
            rate_hz: None,
            time_limit_s: None,
            end_to_end_s: None,
            hang_periods: None,
        },
    )?;
    let mut lockstep_runs = Vec::new();
    for i in 0..options.lockstep_runs {
        progress(&format!(
            "stack: lockstep, the whole scenario ({}/{})",
            i + 1,
            options.lockstep_runs
        ));
        lockstep_runs.push(stack::run(&auv, &lockstep_launch)?);
    }
    lockstep_runs.sort_by(|a, b| a.mission_wall_s.total_cmp(&b.mission_wall_s));
    let lockstep = lockstep_runs
        .get(lockstep_runs.len() / 2)
        .ok_or_else(|| BenchError::Other("no lockstep run".into()))?;
    let sim_s = lockstep.summary.sim_time_s;
    let speed = sim_s / lockstep.mission_wall_s;
    rows.push(value_row(
        "stack",
        format!(
            "lockstep speed, six processes with logging (median of {})",
            lockstep_runs.len()
        ),
        speed,
        "x real time",
    ));
    switch_rows(&mut rows, "lockstep", lockstep);
    let mut no_ipc_runs = Vec::new();
    for i in 0..options.lockstep_runs {
        progress(&format!(
            "in process: the same loop without IPC ({}/{})",
            i + 1,
            options.lockstep_runs
        ));
        no_ipc_runs.push(micro::no_ipc(&launch, &options.scenario, &options.scratch)?);
    }
    no_ipc_runs.sort_by_key(|r| r.wall_ns);
    let no_ipc = &no_ipc_runs[no_ipc_runs.len() / 2];
    let no_ipc_wall_s = no_ipc.wall_ns as f64 / 1e9;
    rows.push(value_row(
        "in process",
        format!(
            "lockstep speed, one process without IPC, with logging (median of {})",
            no_ipc_runs.len()
        ),
        no_ipc.sim_time_s / no_ipc_wall_s,
        "x real time",
    ));
    let ratio = lockstep.mission_wall_s / no_ipc_wall_s;
    rows.push(value_row(
        "stack",
        "lockstep wall time / without IPC",
        ratio,
        "ratio",
    ));
    targets.push(Target::new(
        "lockstep speed",
        speed,
        "x real time",
        true,
        1000.0,
    ));
    targets.push(Target::new(
        "lockstep wall time against no IPC",
        ratio,
        "ratio",
        false,
        2.0,
    ));

    if let Some(startup) = lockstep.startup_ns {
        let ms = startup as f64 / 1e6;
        rows.push(value_row(
            "stack",
            "start-up: `auv run` to the first cycle",
            ms,
            "ms",
        ));
        targets.push(Target::new("start-up", ms, "ms", false, 200.0));
    }
    let largest = memory_rows(&mut rows, "auv run", &rt50);
    targets.push(Target::new(
        "largest resident set of a process, `auv run`",
        largest,
        "MB",
        false,
        10.0,
    ));
    // The same run with one executable playing every role (`auv run --one-executable`), whose
    // processes map pages of every role's code.
    progress("stack: real time at 50 Hz, one executable for every role");
    let one = stack::Starter::OneExecutable(options.exe.clone());
    let run = stack::run(&one, &derived("realtime-50hz", &rt50_variant)?)?;
    let largest = memory_rows(&mut rows, "one executable", &run);
    targets.push(Target::new(
        "largest resident set of a process, one executable for every role",
        largest,
        "MB",
        false,
        10.0,
    ));

    for obstacles in [1, 4, 16] {
        progress(&format!("in process: planner step, {obstacles} obstacles"));
        let d = micro::planner_step(&launch, obstacles, options.planner_batches)
            .map_err(BenchError::Other)?;
        if obstacles == 16 {
            targets.push(Target::new(
                "planner step, 16 obstacles (p50)",
                d.p50_us,
                "us",
                false,
                10.0,
            ));
        }
        rows.push(latency_row(
            "in process",
            format!("planner step, {obstacles} obstacles"),
            d,
            None,
        ));
    }
    progress("in process: logger write path");
    let (rate, bytes) = micro::logger_throughput(&options.scratch, options.logger_cycles, 2)
        .map_err(BenchError::Other)?;
    rows.push(value_row(
        "in process",
        format!(
            "logger into compressed MCAP ({:.1} MB file)",
            bytes as f64 / 1e6
        ),
        rate,
        "samples/s",
    ));
    targets.push(Target::new(
        "logger throughput",
        rate,
        "samples/s",
        true,
        200_000.0,
    ));
    let _ = std::fs::remove_dir_all(&logs);
    Ok(BenchReport {
        machine: machine(),
        quick: options.quick,
        rows,
        targets,
    })
}

impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "machine: {}{}",
            self.machine,
            if self.quick {
                " (quick run: numbers are not the targets')"
            } else {
                ""
            }
        )?;
        writeln!(
            f,
            "{:<11} {:<58} {:>9} {:>9} {:>9} {:>9} {:>7}",
            "group", "measurement (us unless stated)", "p50", "p99", "p99.9", "max", "misses"
        )?;
        for row in &self.rows {
            match (&row.latency, row.value) {
                (Some(d), _) => writeln!(
                    f,
                    "{:<11} {:<58} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>7}",
                    row.group,
                    row.name,
                    d.p50_us,
                    d.p99_us,
                    d.p999_us,
                    d.max_us,
                    row.misses.map_or(String::new(), |m| m.to_string())
                )?,
                (None, Some(v)) => writeln!(
                    f,
                    "{:<11} {:<58} {:>9.3} {}",
                    row.group, row.name, v, row.unit
                )?,
                (None, None) => {}
            }
        }
        writeln!(f, "targets:")?;
        for t in &self.targets {
            writeln!(
                f,
                "  {:<4} {:<48} {:>12.3} {} ({} {})",
                if t.met { "met" } else { "NOT" },
                t.name,
                t.measured,
                t.unit,
                if t.at_least { ">=" } else { "<=" },
                t.bound
            )?;
        }
        Ok(())
    }
}

/// Writes `report` as JSON to `path`.
pub fn write_json(report: &BenchReport, path: &Path) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(report).map_err(std::io::Error::other)?;
    std::fs::write(path, text)
}
