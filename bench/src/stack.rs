//! The stack measured from outside, as a user runs it: `auv run` on a launch file derived from
//! a scenario (clock, rate, duration, deadline and log folder set by the benchmark), its timing
//! report read back from the JSON it writes, and the resident memory of every process sampled
//! from `/proc` while it runs.

use auv_runtime::monotonic_ns;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

#[derive(Debug, thiserror::Error)]
pub enum StackError {
    #[error("{0}")]
    Launch(String),
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
    #[error("`auv run` failed ({code:?}): {stderr}")]
    Run { code: Option<i32>, stderr: String },
    #[error("reading the run's output: {0}")]
    Output(String),
}

/// How the benchmark changes a scenario.
#[derive(Debug, Clone)]
pub struct Variant {
    pub realtime: bool,
    pub rate_hz: Option<f64>,
    pub time_limit_s: Option<f64>,
    pub end_to_end_s: Option<f64>,
    /// `[deadlines] hang_periods`: how many control periods of silence make a process hung.
    pub hang_periods: Option<u32>,
}

/// Memory of one process, kB (from `/proc/PID/status`, the largest seen while it ran).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Memory {
    /// Resident set: anonymous, file-backed and shared pages.
    pub rss_kb: u64,
    /// Private anonymous memory: heap and stacks.
    pub anon_kb: u64,
    /// Shared memory mapped and touched (iceoryx2's segments).
    pub shmem_kb: u64,
    /// Context switches: the process slept (a wait) and was woken, the last count seen.
    pub voluntary_switches: u64,
    /// Context switches: the process was preempted.
    pub involuntary_switches: u64,
}

/// What one `auv run` gave.
#[derive(Debug, Clone)]
pub struct StackRun {
    pub exit_code: Option<i32>,
    /// The timing report (`<log>.timing.json`).
    pub timing: auv_analysis::TimingSummary,
    /// The summary (`<log>.summary.json`).
    pub summary: auv_analysis::Summary,
    /// Wall time of the mission from the start command to its last cycle, s (what `auv run`
    /// prints).
    pub mission_wall_s: f64,
    /// From the spawn of `auv run` to the publish stamp of the first navigation state, ns.
    pub startup_ns: Option<u64>,
    /// Per process name.
    pub memory: BTreeMap<String, Memory>,
    pub log: PathBuf,
}

/// Writes the launch text of `scenario` changed as `variant` says, logging into `log_dir`.
pub fn derive_launch(
    scenario: &Path,
    variant: &Variant,
    log_dir: &Path,
    out: &Path,
) -> Result<(), StackError> {
    let text = std::fs::read_to_string(scenario)?;
    let mut table: toml::Table = toml::from_str(&text)
        .map_err(|e| StackError::Launch(format!("{}: {e}", scenario.display())))?;
    let section = |table: &mut toml::Table, name: &str| -> Result<toml::Table, StackError> {
        match table.remove(name) {
            None => Ok(toml::Table::new()),
            Some(toml::Value::Table(t)) => Ok(t),
            Some(_) => Err(StackError::Launch(format!("[{name}] is not a table"))),
        }
    };
    let mut mission = section(&mut table, "mission")?;
    let clock = if variant.realtime {
        "realtime"
    } else {
        "lockstep"
    };
    mission.insert("clock".into(), clock.into());
    if let Some(rate) = variant.rate_hz {
        mission.insert("control_rate_hz".into(), rate.into());
    }
    if let Some(limit) = variant.time_limit_s {
        mission.insert("time_limit_s".into(), limit.into());
    }
    table.insert("mission".into(), mission.into());
    if variant.end_to_end_s.is_some() || variant.hang_periods.is_some() {
        let mut deadlines = section(&mut table, "deadlines")?;
        if let Some(deadline) = variant.end_to_end_s {
            deadlines.insert("end_to_end_s".into(), deadline.into());
        }
        if let Some(periods) = variant.hang_periods {
            deadlines.insert("hang_periods".into(), i64::from(periods).into());
        }
        table.insert("deadlines".into(), deadlines.into());
    }
    let mut logger = section(&mut table, "logger")?;
    let dir = log_dir
        .to_str()
        .ok_or_else(|| StackError::Launch("log folder is not UTF-8".into()))?;
    logger.insert("dir".into(), dir.into());
    table.insert("logger".into(), logger.into());
    let text = toml::to_string(&table).map_err(|e| StackError::Launch(e.to_string()))?;
    std::fs::write(out, text)?;
    Ok(())
}

/// The number after `key` on its line of `/proc/PID/status`.
fn status_kb(status: &str, key: &str) -> u64 {
    status
        .lines()
        .find_map(|l| l.strip_prefix(key))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

fn memory_of(pid: u32) -> Option<(String, Memory)> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let name = status
        .lines()
        .next()?
        .strip_prefix("Name:")?
        .trim()
        .to_string();
    Some((
        name,
        Memory {
            rss_kb: status_kb(&status, "VmRSS:"),
            anon_kb: status_kb(&status, "RssAnon:"),
            shmem_kb: status_kb(&status, "RssShmem:"),
            voluntary_switches: status_kb(&status, "voluntary_ctxt_switches:"),
            involuntary_switches: status_kb(&status, "nonvoluntary_ctxt_switches:"),
        },
    ))
}

fn children_of(pid: u32) -> Vec<u32> {
    std::fs::read_to_string(format!("/proc/{pid}/task/{pid}/children"))
        .unwrap_or_default()
        .split_whitespace()
        .filter_map(|p| p.parse().ok())
        .collect()
}

/// The name a child process gives itself (`PR_SET_NAME`) is its program name; the supervisor
/// is `auv`.
fn process_label(name: &str) -> String {
    match name {
        "auv" => "auv-supervisor".to_string(),
        other => other.to_string(),
    }
}

/// How often the memory of the processes is sampled.
const MEMORY_SAMPLE_PERIOD: Duration = Duration::from_millis(100);

/// What starts a run.
#[derive(Debug, Clone, PartialEq)]
pub enum Starter {
    /// `auv run LAUNCH`: as a user starts a run (handed to the executable of each process when
    /// they are of the same build as `auv`).
    Auv(PathBuf),
    /// `auv run --one-executable LAUNCH`: the one executable plays every role.
    OneExecutable(PathBuf),
}

impl Starter {
    fn command(&self, launch: &Path) -> Command {
        let (Starter::Auv(exe) | Starter::OneExecutable(exe)) = self;
        let mut c = Command::new(exe);
        c.arg("run");
        if let Starter::OneExecutable(_) = self {
            c.arg("--one-executable");
        }
        c.arg(launch);
        c
    }
}

/// Runs `LAUNCH` as `starter` says to its end.
pub fn run(starter: &Starter, launch: &Path) -> Result<StackRun, StackError> {
    let spawned_ns = monotonic_ns();
    let mut child = starter
        .command(launch)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()?;
    let pid = child.id();
    let mut stdout = child
        .stdout
        .take()
        .ok_or_else(|| StackError::Output("stdout".into()))?;
    let mut stderr = child
        .stderr
        .take()
        .ok_or_else(|| StackError::Output("stderr".into()))?;
    let out_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let mut memory: BTreeMap<String, Memory> = BTreeMap::new();
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break status;
        }
        for p in std::iter::once(pid).chain(children_of(pid)) {
            if let Some((name, m)) = memory_of(p) {
                let entry = memory.entry(process_label(&name)).or_default();
                entry.rss_kb = entry.rss_kb.max(m.rss_kb);
                entry.anon_kb = entry.anon_kb.max(m.anon_kb);
                entry.shmem_kb = entry.shmem_kb.max(m.shmem_kb);
                entry.voluntary_switches = entry.voluntary_switches.max(m.voluntary_switches);
                entry.involuntary_switches = entry.involuntary_switches.max(m.involuntary_switches);
            }
        }
        std::thread::sleep(MEMORY_SAMPLE_PERIOD);
    };
    let out = out_reader.join().unwrap_or_default();
    let err = err_reader.join().unwrap_or_default();
    let code = status.code();
    if !matches!(code, Some(0) | Some(3)) {
        return Err(StackError::Run { code, stderr: err });
    }
    let log = out
        .lines()
        .find_map(|l| {
            let mut words = l.split_whitespace();
            (words.next() == Some("log"))
                .then(|| words.next())
                .flatten()
        })
        .map(PathBuf::from)
        .ok_or_else(|| StackError::Output(format!("no log line in: {out}")))?;
    let mission_wall_s = out
        .lines()
        .find_map(|l| {
            let (_, rest) = l.split_once(" in ")?;
            rest.split_once(" s wall time")?
                .0
                .trim()
                .parse::<f64>()
                .ok()
        })
        .ok_or_else(|| StackError::Output(format!("no wall time in: {out}")))?;
    fn json<T: serde::de::DeserializeOwned>(log: &Path, ext: &str) -> Result<T, StackError> {
        let path = log.with_extension(ext);
        let text = std::fs::read_to_string(&path)?;
        serde_json::from_str(&text)
            .map_err(|e| StackError::Output(format!("{}: {e}", path.display())))
    }
    let startup_ns = first_nav_published(&log).map(|ns| ns.saturating_sub(spawned_ns));
    Ok(StackRun {
        exit_code: code,
        timing: json(&log, "timing.json")?,
        summary: json(&log, "summary.json")?,
        mission_wall_s,
        startup_ns,
        memory,
        log,
    })
}

/// The publish stamp of the first navigation state in a log.
fn first_nav_published(log: &Path) -> Option<u64> {
    use ipc_types::Topic;
    let topic = ipc_types::NavState::service_name(ipc_types::ProcessKind::Plant);
    let messages = auv_logger::read_messages(log).ok()?;
    messages
        .iter()
        .filter(|m| m.topic == topic)
        .filter_map(|m| serde_json::from_value::<ipc_types::NavState>(m.json.clone()).ok())
        .map(|n| n.header.publish_ns)
        .min()
}
