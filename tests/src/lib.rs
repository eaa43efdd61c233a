//! Helpers of the multi-process tests in `tests/tests/`: a [`Scratch`] folder per test (removed
//! afterwards), [`run_auv`] to run the real `auv` command on a launch file and capture what it
//! said ([`RunResult`]), [`topic_samples`] to read a run's MCAP back per topic, and
//! [`check_log_times`] to check a log's clock, [`leftovers`] to list what a run left in `/dev/shm` and the iceoryx2 root
//! ([`files_of_supervisors`]: of every run a supervisor process started), [`processes_of_run`]
//! to find a run's processes, [`replay_auv`] to replay one process against a log
//! ([`ReplayResult`]), [`start_run`] to start a run in the background and wait until it has
//! started ([`StartedRun`], on a [`long_realtime_launch`]: [`start_long_run`]), [`wait_gone`] to wait for a process
//! to end, [`wait_in_dir`] to wait for files to appear in a folder, [`SHORT_MISSION`], the
//! quick mission most tests fly, [`soak`], the long real-time run that `scripts/soak` and
//! the `soak` test share, and [`campaign`], the small campaign the campaign and Slurm tests fly.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU32, Ordering};

pub mod campaign;
mod machine;
pub mod soak;

pub use machine::*;

/// A straight 120 m leg at 30 m depth with one static obstacle beside it.
pub const SHORT_MISSION: &str = r#"
[mission]
name = "short"
control_rate_hz = 20.0
time_limit_s = 120.0

[vehicle]
position_m = [0.0, 0.0, 30.0]
heading_deg = 0.0

[planner]
waypoints_m = [[0.0, 0.0, 30.0], [120.0, 0.0, 30.0]]
acceptance_radius_m = 10.0
vehicle_radius_m = 5.0
avoidance_radius_m = 60.0
max_pitch_cmd_deg = 30.0
algorithm = { kind = "vff", attract_magnitude = 1.0, track_magnitude = 0.5, repulse_magnitude = 2.0 }

[[obstacles]]
id = 1
position_m = [60.0, 45.0, 30.0]
velocity_mps = [0.0, 0.5, 0.0]
radius_m = 10.0
"#;

/// A fresh folder below the system's temporary folder, removed on drop.
pub struct Scratch {
    pub path: PathBuf,
}

impl Scratch {
    pub fn new(name: &str) -> Scratch {
        static COUNTER: AtomicU32 = AtomicU32::new(0);
        let n = COUNTER.fetch_add(1, Ordering::SeqCst);
        let path = std::env::temp_dir()
            .join("auv-tests")
            .join(format!("{name}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).expect("scratch folder");
        Scratch { path }
    }

    /// Writes `text` to `name` inside the folder.
    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.path.join(name);
        std::fs::write(&path, text).expect("write");
        path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

/// What one `auv run` did.
#[derive(Debug)]
pub struct RunResult {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    /// From the summary line `run ID in ...`.
    pub run_id: Option<String>,
    /// From the summary line `log PATH`.
    pub log: Option<PathBuf>,
}

/// Runs `auv run LAUNCH` with `cwd` as the working directory (so `logs/` lands there).
pub fn run_auv(auv: &Path, launch: &Path, cwd: &Path) -> RunResult {
    let output = Command::new(auv)
        .arg("run")
        .arg(launch)
        .current_dir(cwd)
        .output()
        .expect("auv runs");
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    let run_id = stdout
        .split_whitespace()
        .skip_while(|w| *w != "run")
        .nth(1)
        .map(str::to_string);
    let log = stdout
        .lines()
        .find_map(|l| l.trim().strip_prefix("log "))
        .map(|p| cwd.join(p.trim()));
    RunResult {
        code: output.status.code(),
        stdout,
        stderr,
        run_id,
        log,
    }
}

/// A real-time copy of `launch/default.toml` in `scratch`: a run long enough to look at while it
/// goes.
pub fn long_realtime_launch(scratch: &Scratch) -> PathBuf {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../launch/default.toml"),
    )
    .expect("default launch file")
    .replace("clock = \"lockstep\"", "clock = \"realtime\"");
    scratch.write("long.toml", &text)
}

/// `auv run` on a [`long_realtime_launch`] in `scratch`, started with [`start_run`].
pub fn start_long_run(auv: &Path, scratch: &Scratch) -> StartedRun {
    let launch = long_realtime_launch(scratch);
    let mut command = Command::new(auv);
    command.arg("run").arg(&launch).current_dir(&scratch.path);
    start_run(command)
}

/// A run going on in the background, every child joined.
pub struct StartedRun {
    /// The supervisor (`auv run` or `auv-supervisor`).
    pub supervisor: std::process::Child,
    pub run_id: String,
    /// The children's pids, in the order of the start line.
    pub pids: Vec<u32>,
    /// Its output (read it to say why a run ended as it did).
    pub output: RunOutput,
}

/// Starts `command`, a run (`auv run LAUNCH`, `auv-supervisor LAUNCH`), with its standard
/// output read here and its standard error dropped, and returns once it says every child has
/// joined.
pub fn start_run(mut command: Command) -> StartedRun {
    use std::io::{BufRead, BufReader};
    static RUNS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let n = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join("auv-tests");
    std::fs::create_dir_all(&dir).expect("the tests' folder");
    let output = RunOutput(dir.join(format!("output-{}-{n}.txt", std::process::id())));
    let file = std::fs::File::create(&output.0).expect("a file for the run's output");
    let rest = file.try_clone().expect("the output file, again");
    let mut supervisor = command
        .stdout(std::process::Stdio::piped())
        .stderr(file)
        .spawn()
        .expect("the run starts");
    let stdout = supervisor.stdout.take().expect("stdout");
    // `auv: run RUN_ID started: logger PID, plant PID, ...`
    let mut lines = BufReader::new(stdout).lines();
    let started = lines
        .by_ref()
        .map_while(Result::ok)
        .find(|l| l.contains(" started: "))
        .expect("a start line");
    // The rest of standard output (events, the summary) goes on into the file beside standard
    // error, so the run never writes into a closed pipe and a failing test can say what it saw.
    std::thread::spawn(move || {
        use std::io::Write;
        let mut rest = rest;
        for line in lines.map_while(Result::ok) {
            let _ = writeln!(rest, "{line}");
        }
    });
    let run_id = started
        .split_whitespace()
        .nth(2)
        .expect("run id")
        .to_string();
    let pids = started
        .split(": ")
        .nth(2)
        .expect("pids")
        .split(", ")
        .map(|p| {
            p.split_whitespace()
                .nth(1)
                .and_then(|pid| pid.parse().ok())
                .expect("a pid")
        })
        .collect();
    StartedRun {
        supervisor,
        run_id,
        pids,
        output,
    }
}

/// The file that holds a [`StartedRun`]'s standard error and what it wrote on standard output
/// after its start line, removed when dropped.
pub struct RunOutput(PathBuf);

impl RunOutput {
    /// What the run wrote so far.
    pub fn text(&self) -> String {
        std::fs::read_to_string(&self.0).unwrap_or_default()
    }
}

impl Drop for RunOutput {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// A clock stamp of a logged sample, ns: a decimal string ([`ipc_types::StampText`]).
pub fn stamp_ns(value: &Value) -> Option<u64> {
    value.as_str()?.parse().ok()
}

/// Every message of the log, grouped by topic in file order, as JSON.
pub fn topic_samples(log: &Path) -> std::collections::BTreeMap<String, Vec<Value>> {
    let mut topics = std::collections::BTreeMap::<String, Vec<Value>>::new();
    for m in auv_logger::read_messages(log).expect("log reads") {
        topics.entry(m.topic).or_default().push(m.json);
    }
    topics
}

/// The clock a log's times should be on, for [`check_log_times`].
#[derive(Debug, Clone, Copy)]
pub enum ExpectedClock {
    /// Log time is the sample's simulation time.
    Simulation,
    /// Log time is wall-clock time since the UNIX epoch, inside this window (ns).
    Wall { from_ns: u64, to_ns: u64 },
}

/// Wall-clock time, ns since the UNIX epoch.
pub fn unix_now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .expect("the clock is after 1970")
        .as_nanos() as u64
}

/// The time stamps of a log: its `time` metadata names the base; every message's publish time
/// is its log time; a sample's log time is its simulation time, or (wall) its publish stamp
/// moved by the offset the metadata states and inside the window of the run; every scene
/// update, transform and pose is at the log time of a navigation sample.
pub fn check_log_times(log: &Path, clock: ExpectedClock) {
    let file = auv_logger::LogFile::open(log).expect("log");
    let time = file
        .metadata()
        .expect("metadata")
        .into_iter()
        .find(|m| m.name == auv_logger::time::TIME_METADATA)
        .expect("a time metadata record");
    let offset: i128 = match clock {
        ExpectedClock::Simulation => {
            assert_eq!(time.entries["base"], "simulation", "{time:?}");
            0
        }
        ExpectedClock::Wall { .. } => {
            assert_eq!(time.entries["base"], "wall", "{time:?}");
            time.entries["realtime_minus_monotonic_ns"]
                .parse()
                .expect("offset")
        }
    };
    let messages = file.messages().expect("messages");
    let mut nav_times = std::collections::BTreeSet::new();
    for m in &messages {
        assert_eq!(m.log_time_ns, m.publish_time_ns, "{}", m.topic);
        if let ExpectedClock::Wall { from_ns, to_ns } = clock {
            assert!(
                (from_ns..=to_ns).contains(&m.log_time_ns),
                "{} at {} ns, outside the run's {from_ns}..{to_ns}",
                m.topic,
                m.log_time_ns
            );
        }
        let header = &m.json["header"];
        if header.is_null() {
            continue;
        }
        let expected = match clock {
            ExpectedClock::Simulation => {
                (header["sim_time_s"].as_f64().expect("sim time") * 1e9).round() as i128
            }
            ExpectedClock::Wall { .. } => {
                i128::from(stamp_ns(&header["publish_ns"]).expect("publish stamp")) + offset
            }
        };
        assert_eq!(
            i128::from(m.log_time_ns),
            expected,
            "{}: {}",
            m.topic,
            m.json
        );
        if m.topic == <ipc_types::NavState as ipc_types::Topic>::NAME {
            nav_times.insert(m.log_time_ns);
        }
    }
    let scene: Vec<&auv_logger::LoggedMessage> = messages
        .iter()
        .filter(|m| m.topic.starts_with("auv/scene"))
        .collect();
    assert!(!scene.is_empty(), "no scene in {}", log.display());
    for m in scene {
        assert!(
            nav_times.contains(&m.log_time_ns),
            "{} at {} ns, which no navigation sample has",
            m.topic,
            m.log_time_ns
        );
    }
}

/// The cycle numbers of a topic's samples.
pub fn cycles(samples: &[Value]) -> Vec<u64> {
    samples
        .iter()
        .map(|s| s["header"]["cycle"].as_u64().expect("cycle"))
        .collect()
}

/// The samples with the one field that differs between runs (the publish stamp) removed.
pub fn without_stamps(samples: &[Value]) -> Vec<Value> {
    samples
        .iter()
        .map(|s| {
            let mut s = s.clone();
            if let Some(h) = s.get_mut("header").and_then(Value::as_object_mut) {
                h.remove("publish_ns");
            }
            s
        })
        .collect()
}

/// Runs the independent strict MCAP reader (`tests/python/check_mcap.py`) on `log`. Returns
/// `None` when Python's `mcap` package is missing and `AUV_REQUIRE_PYTHON_MCAP` is not set;
/// panics when it is set and the package is missing.
pub fn python_check(log: &Path, topics: &[&str]) -> Option<String> {
    python_check_with(log, topics, &[])
}

/// [`python_check`] that also validates every message against its channel's embedded JSON
/// schema (with Python's `jsonschema`; about a millisecond a message).
pub fn python_check_schemas(log: &Path, topics: &[&str]) -> Option<String> {
    python_check_with(log, topics, &["--validate-schemas"])
}

fn python_check_with(log: &Path, topics: &[&str], extra: &[&str]) -> Option<String> {
    let has_mcap = Command::new("python3")
        .args(["-c", "import mcap, jsonschema"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_mcap {
        assert!(
            std::env::var_os("AUV_REQUIRE_PYTHON_MCAP").is_none(),
            "AUV_REQUIRE_PYTHON_MCAP is set but Python's mcap or jsonschema package is missing"
        );
        eprintln!(
            "note: Python's mcap or jsonschema package is missing; the strict reader check is skipped"
        );
        return None;
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/check_mcap.py");
    let mut command = Command::new("python3");
    command.arg(script);
    for t in topics {
        command.args(["--expect-topic", t]);
    }
    command.args(extra);
    let output = command.arg(log).output().expect("python runs");
    assert!(
        output.status.success(),
        "strict reader refused {}: {}{}",
        log.display(),
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    Some(String::from_utf8_lossy(&output.stdout).into_owned())
}

/// What one `auv replay` said.
#[derive(Debug)]
pub struct ReplayResult {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    /// From `(run ID)`: the replay's own run, whose files must be gone.
    pub run_id: Option<String>,
}

/// Runs `auv replay LOG --process PROCESS` with `extra` arguments (`--set`, `--launch`).
pub fn replay_auv(auv: &Path, log: &Path, process: &str, extra: &[&str]) -> ReplayResult {
    let output = Command::new(auv)
        .arg("replay")
        .arg(log)
        .args(["--process", process])
        .args(extra)
        .output()
        .expect("auv runs");
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let run_id = stdout
        .split("(run ")
        .nth(1)
        .and_then(|rest| rest.split(')').next())
        .map(str::to_string);
    ReplayResult {
        code: output.status.code(),
        stdout,
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
        run_id,
    }
}
