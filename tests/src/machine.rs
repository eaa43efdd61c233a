//! What runs leave on the machine and how their processes are found, waited for and ended:
//! files of a run in `/dev/shm` and the iceoryx2 root, a run's processes, orphans, signals.

use rustix::fs::inotify;
use rustix::process::{kill_process, Pid, Signal};
use std::os::fd::AsFd;
use std::path::{Path, PathBuf};
use std::time::Duration;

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

/// Waits up to `timeout` for process `pid` (any process, not only a child) to end; true when it
/// has. Sleeps on the process's pidfd, no polling.
pub fn wait_gone(pid: u32, timeout: std::time::Duration) -> bool {
    let Ok(fd) = auv_os::pidfd_open(pid) else {
        return true; // no such process
    };
    readable_within(&fd, timeout).unwrap_or(false)
}

/// Sleeps until `fd` is readable (true) or `timeout` has passed (false, and so when a signal
/// ended the sleep first).
pub(crate) fn readable_within(fd: impl AsFd, timeout: Duration) -> std::io::Result<bool> {
    use rustix::event::{poll, PollFd, PollFlags, Timespec};
    let mut fds = [PollFd::new(&fd, PollFlags::IN)];
    let timeout = Timespec {
        tv_sec: timeout.as_secs().min(i64::MAX as u64) as i64,
        tv_nsec: timeout.subsec_nanos().into(),
    };
    match poll(&mut fds, Some(&timeout)) {
        Ok(ready) => Ok(ready > 0),
        Err(rustix::io::Errno::INTR) => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// What [`wait_in_dir`] wakes for, to be or-ed together (inotify's masks).
pub mod dir_events {
    use rustix::fs::inotify::WatchFlags;
    /// A file created in the folder.
    pub const CREATED: u32 = WatchFlags::CREATE.bits();
    /// A file moved into it (a rename into place).
    pub const MOVED_IN: u32 = WatchFlags::MOVED_TO.bits();
    /// A file in it written to.
    pub const WRITTEN: u32 = WatchFlags::MODIFY.bits();
}

/// Waits up to `timeout` until `done()` holds, woken by every `events` ([`dir_events`]) of
/// the files in `dir` (created first when missing) instead of polling; true when it held.
pub fn wait_in_dir(
    dir: &Path,
    events: u32,
    timeout: std::time::Duration,
    mut done: impl FnMut() -> bool,
) -> bool {
    std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    let fd = inotify::init(inotify::CreateFlags::CLOEXEC)
        .unwrap_or_else(|e| panic!("inotify_init1: {e}"));
    inotify::add_watch(&fd, dir, inotify::WatchFlags::from_bits_retain(events))
        .unwrap_or_else(|e| panic!("inotify_add_watch: {e}"));
    // The watch is in place before the first look: no change between the two is missed.
    let deadline = std::time::Instant::now() + timeout;
    loop {
        if done() {
            break true;
        }
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        if left.is_zero() {
            break false;
        }
        if readable_within(&fd, left).unwrap_or(false) {
            let mut events = [0u8; 4096];
            let _ = rustix::io::read(&fd, &mut events);
        }
    }
}

/// Makes this process the reaper of its orphaned descendants (`PR_SET_CHILD_SUBREAPER`): the
/// children of a supervisor killed by a test become the test's, so [`orphans`] finds every one,
/// even one started a moment before the kill.
pub fn become_subreaper() {
    // The flag is any non-zero argument: 1, as `Pid::INIT`.
    rustix::process::set_child_subreaper(Some(Pid::INIT)).unwrap_or_else(|e| panic!("prctl: {e}"));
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
    let Some(pid) = as_pid(pid) else {
        return;
    };
    if kill {
        let _ = kill_process(pid, Signal::KILL);
    }
    let _ = rustix::process::waitpid(Some(pid), rustix::process::WaitOptions::empty());
}

/// The effective user id of this process.
pub fn effective_uid() -> u32 {
    rustix::process::geteuid().as_raw()
}

/// Sends SIGTERM to process `pid`.
pub fn terminate(pid: u32) {
    if let Some(pid) = as_pid(pid) {
        let _ = kill_process(pid, Signal::TERM);
    }
}

/// Sends SIGINT to process `pid` (what Ctrl-C at a terminal sends).
pub fn interrupt(pid: u32) {
    if let Some(pid) = as_pid(pid) {
        let _ = kill_process(pid, Signal::INT);
    }
}

/// `pid` as one process's id: `None` for 0 and for numbers beyond `i32`, which would name a
/// process group or every process to `kill(2)` and `waitpid(2)`.
fn as_pid(pid: u32) -> Option<Pid> {
    i32::try_from(pid).ok().and_then(Pid::from_raw)
}

/// The iceoryx2 files of the runs of every supervisor in `pids` (see [`all_run_files`]).
pub fn files_of_supervisors(pids: &[u32]) -> Vec<PathBuf> {
    all_run_files()
        .into_iter()
        .filter(|(pid, _)| pids.contains(pid))
        .map(|(_, path)| path)
        .collect()
}
