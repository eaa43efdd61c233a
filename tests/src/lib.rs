//! Helpers of the multi-process tests in `tests/tests/`: a [`Scratch`] folder per test (removed
//! afterwards), [`run_auv`] to run the real `auv` command on a launch file and capture what it
//! said ([`RunResult`]), [`topic_samples`] to read a run's MCAP back per topic, and
//! [`check_log_times`] to check a log's clock, [`leftovers`] to list what a run left in `/dev/shm` and the iceoryx2 root
//! ([`files_of_supervisors`]: of every run a supervisor process started), [`processes_of_run`]
//! to find a run's processes, [`replay_auv`] to replay one process against a log
//! ([`ReplayResult`]), [`start_run`] to start a run in the background and wait until it has
//! started ([`StartedRun`], on a [`long_realtime_launch`]: [`start_long_run`]), [`wait_gone`] to wait for a process
//! to end, [`wait_in_dir`] to wait for files to appear in a folder, [`SHORT_MISSION`], the
//! quick mission most tests fly, and [`soak`], the long real-time run that `scripts/soak` and
//! the `soak` test share.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU32, Ordering};

pub mod soak;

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

/// What run `run_id` left behind: files in `/dev/shm` with its prefix and its iceoryx2 folder.
pub fn leftovers(run_id: &str) -> Vec<PathBuf> {
    leftovers_of(run_id, effective_uid())
}

/// What run `run_id` of user `uid` left behind.
pub fn leftovers_of(run_id: &str, uid: u32) -> Vec<PathBuf> {
    let prefix = format!("auv_{run_id}_");
    let mut found: Vec<PathBuf> = std::fs::read_dir("/dev/shm")
        .map(|d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
                .map(|e| e.path())
                .collect()
        })
        .unwrap_or_default();
    let root = auv_runtime::iceoryx_root_of(uid).join(run_id);
    if root.exists() {
        found.push(root);
    }
    found
}

/// Every file of this stack in `/dev/shm` and every run folder in the iceoryx2 root, with the
/// pid of the supervisor whose run it belongs to: run ids begin with the supervisor's pid
/// (`<pid>-<nanoseconds>`).
pub fn all_run_files() -> Vec<(u32, PathBuf)> {
    let mut found = Vec::new();
    let root = auv_runtime::iceoryx_root();
    for (dir, strip) in [(Path::new("/dev/shm"), "auv_"), (root.as_path(), "")] {
        let Ok(entries) = std::fs::read_dir(dir) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let pid = name
                .strip_prefix(strip)
                .and_then(|n| n.split_once('-'))
                .and_then(|(pid, _)| pid.parse::<u32>().ok());
            if let Some(pid) = pid {
                found.push((pid, e.path()));
            }
        }
    }
    found.sort();
    found
}

/// The iceoryx2 files of every run supervisor process `pid` started (see [`all_run_files`]).
pub fn files_of_supervisor(pid: u32) -> Vec<PathBuf> {
    files_of_supervisors(&[pid])
}

/// What the open file descriptors of process `pid` point at (`/proc/PID/fd`).
pub fn open_files(pid: u32) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(format!("/proc/{pid}/fd")) else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter_map(|e| std::fs::read_link(e.path()).ok())
        .collect()
}

/// The command lines of the live processes that belong to run `run_id` (its children are
/// started with `--run-id RUN_ID`); a `run_id` ending in `-` matches every run id it begins.
pub fn processes_of_run(run_id: &str) -> Vec<String> {
    let needle = if run_id.ends_with('-') {
        format!("--run-id\0{run_id}")
    } else {
        format!("--run-id\0{run_id}\0")
    };
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter_map(|e| std::fs::read(e.path().join("cmdline")).ok())
        .map(|c| String::from_utf8_lossy(&c).into_owned())
        .filter(|c| c.contains(&needle))
        .map(|c| c.replace('\0', " "))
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

/// Waits up to `timeout` for process `pid` (any process, not only a child) to end; true when it
/// has. Sleeps on the process's pidfd, no polling.
pub fn wait_gone(pid: u32, timeout: std::time::Duration) -> bool {
    let Ok(fd) = auv_os::pidfd_open(pid) else {
        return true; // no such process
    };
    let mut pfd = libc::pollfd {
        fd: std::os::fd::AsRawFd::as_raw_fd(&fd),
        events: libc::POLLIN,
        revents: 0,
    };
    // SAFETY: one valid pollfd, on a descriptor that lives until the end of the function.
    let ready = unsafe { libc::poll(&mut pfd, 1, timeout.as_millis() as i32) };
    ready == 1
}

/// What [`wait_in_dir`] wakes for, to be or-ed together (inotify's masks).
pub mod dir_events {
    /// A file created in the folder.
    pub const CREATED: u32 = libc::IN_CREATE;
    /// A file moved into it (a rename into place).
    pub const MOVED_IN: u32 = libc::IN_MOVED_TO;
    /// A file in it written to.
    pub const WRITTEN: u32 = libc::IN_MODIFY;
}

/// Waits up to `timeout` until `done()` holds, woken by every `events` ([`dir_events`]) of
/// the files in `dir` (created first when missing) instead of polling; true when it held.
pub fn wait_in_dir(
    dir: &Path,
    events: u32,
    timeout: std::time::Duration,
    mut done: impl FnMut() -> bool,
) -> bool {
    use std::os::unix::ffi::OsStrExt;
    std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let path = std::ffi::CString::new(dir.as_os_str().as_bytes()).expect("a path without NUL");
    // SAFETY: inotify_init1 takes flags and returns a new descriptor or -1.
    let fd = unsafe { libc::inotify_init1(libc::IN_CLOEXEC) };
    assert!(
        fd >= 0,
        "inotify_init1: {}",
        std::io::Error::last_os_error()
    );
    // SAFETY: a valid descriptor and a NUL-terminated path.
    let watch = unsafe { libc::inotify_add_watch(fd, path.as_ptr(), events) };
    assert!(
        watch >= 0,
        "inotify_add_watch: {}",
        std::io::Error::last_os_error()
    );
    // The watch is in place before the first look: no change between the two is missed.
    let deadline = std::time::Instant::now() + timeout;
    let held = loop {
        if done() {
            break true;
        }
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        if left.is_zero() {
            break false;
        }
        let mut pfd = libc::pollfd {
            fd,
            events: libc::POLLIN,
            revents: 0,
        };
        // SAFETY: one valid pollfd.
        let ready =
            unsafe { libc::poll(&mut pfd, 1, left.as_millis().min(i32::MAX as u128) as i32) };
        if ready == 1 {
            let mut events = [0u8; 4096];
            // SAFETY: reads at most the buffer's length into it.
            unsafe { libc::read(fd, events.as_mut_ptr().cast(), events.len()) };
        }
    };
    // SAFETY: `fd` is ours to close.
    unsafe { libc::close(fd) };
    held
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

/// Makes this process the reaper of its orphaned descendants (`PR_SET_CHILD_SUBREAPER`): the
/// children of a supervisor killed by a test become the test's, so [`orphans`] finds every one,
/// even one started a moment before the kill.
pub fn become_subreaper() {
    // SAFETY: prctl with PR_SET_CHILD_SUBREAPER takes a flag and has no memory effects.
    let result = unsafe { libc::prctl(libc::PR_SET_CHILD_SUBREAPER, 1 as libc::c_ulong) };
    assert_eq!(result, 0, "prctl: {}", std::io::Error::last_os_error());
}

/// The processes whose parent is this process, except `except`: after a supervisor is killed,
/// its orphaned children (see [`become_subreaper`]).
pub fn orphans(except: &[u32]) -> Vec<u32> {
    let me = std::process::id();
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|pid| !except.contains(pid))
        .filter(|pid| {
            std::fs::read_to_string(format!("/proc/{pid}/status")).is_ok_and(|s| {
                s.lines()
                    .find_map(|l| l.strip_prefix("PPid:"))
                    .and_then(|p| p.trim().parse::<u32>().ok())
                    == Some(me)
            })
        })
        .collect()
}

/// What process `pid` is and where it waits, for a failure message: its name, state, kernel
/// wait channel, pending and caught signals, and each thread's kernel stack where readable.
pub fn describe(pid: u32) -> String {
    let read =
        |what: &str| std::fs::read_to_string(format!("/proc/{pid}/{what}")).unwrap_or_default();
    let status = read("status");
    let field = |name: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .map(str::trim)
            .unwrap_or("?")
            .to_string()
    };
    let mut text = format!(
        "{} ({}), wchan {}, SigPnd {} ShdPnd {} SigBlk {} SigCgt {}",
        read("cmdline").replace('\0', " ").trim(),
        field("State:"),
        read("wchan"),
        field("SigPnd:"),
        field("ShdPnd:"),
        field("SigBlk:"),
        field("SigCgt:"),
    );
    if let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) {
        for task in tasks.flatten() {
            let tid = task.file_name().to_string_lossy().into_owned();
            let comm = read(&format!("task/{tid}/comm"));
            let stack = read(&format!("task/{tid}/stack"));
            let syscall = read(&format!("task/{tid}/syscall"));
            text.push_str(&format!(
                "\n  thread {tid} {}, syscall {}: {}",
                comm.trim(),
                syscall.trim(),
                stack.trim().replace('\n', " | ")
            ));
        }
    }
    text
}

/// Collects the exit status of child `pid` that has ended (or ends it first with SIGKILL when
/// `kill` is set), so no zombie is left.
pub fn reap(pid: u32, kill: bool) {
    let pid = pid as libc::pid_t;
    if kill {
        // SAFETY: kill sends a signal to a process of ours.
        unsafe { libc::kill(pid, libc::SIGKILL) };
    }
    let mut status = 0;
    // SAFETY: waitpid on our own child with a valid status pointer.
    unsafe { libc::waitpid(pid, &mut status, 0) };
}

/// The effective user id of this process.
pub fn effective_uid() -> u32 {
    // SAFETY: geteuid cannot fail.
    unsafe { libc::geteuid() }
}

/// Sends SIGTERM to process `pid`.
pub fn terminate(pid: u32) {
    // SAFETY: kill sends a signal and touches no memory.
    unsafe { libc::kill(pid as libc::pid_t, libc::SIGTERM) };
}

/// Sends SIGINT to process `pid` (what Ctrl-C at a terminal sends).
pub fn interrupt(pid: u32) {
    // SAFETY: kill sends a signal and touches no memory.
    unsafe { libc::kill(pid as libc::pid_t, libc::SIGINT) };
}

/// The iceoryx2 files of the runs of every supervisor in `pids` (see [`all_run_files`]).
pub fn files_of_supervisors(pids: &[u32]) -> Vec<PathBuf> {
    all_run_files()
        .into_iter()
        .filter(|(pid, _)| pids.contains(pid))
        .map(|(_, path)| path)
        .collect()
}
