//! The child processes of a run, from the parent's side: [`Programs`] says what they are
//! started from, [`ChildProcess`] starts one, watches it through its pidfd and stops it.

use crate::{BuildId, RunId, Wakeable};
use ipc_types::ProcessKind;
use rustix::process::{kill_process, Pid, Signal};
use std::io::{BufRead, Write};
use std::os::fd::{AsFd, BorrowedFd, OwnedFd};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Where the executables of the child processes are.
#[derive(Debug, Clone, PartialEq)]
pub enum Programs {
    /// One executable plays every role: `PROGRAM child NAME ...` (the `auv` command).
    MultiCall(PathBuf),
    /// One executable per process (`auv-plant`, `auv-sonar`, ...) in this folder.
    Directory(PathBuf),
}

impl Programs {
    fn program(&self, process: ProcessKind) -> PathBuf {
        match self {
            Programs::MultiCall(program) => program.clone(),
            Programs::Directory(dir) => dir.join(process.binary()),
        }
    }

    fn command(&self, process: ProcessKind) -> Command {
        let mut command = Command::new(self.program(process));
        if let Programs::MultiCall(_) = self {
            command.args([crate::MULTI_CALL_COMMAND, process.name()]);
        }
        command
    }

    /// The first executable that is missing, if any.
    pub fn missing(&self) -> Option<PathBuf> {
        ProcessKind::CHILDREN
            .iter()
            .map(|p| self.program(*p))
            .find(|path| !is_executable(path))
    }

    /// The first executable that does not carry the build identity `id` (it was built from
    /// other sources, or is no executable of ours), if any. One executable for every role is
    /// the caller's own and always of its build.
    pub fn other_build(&self, id: &BuildId) -> Option<PathBuf> {
        match self {
            Programs::MultiCall(_) => None,
            Programs::Directory(_) => ProcessKind::CHILDREN
                .iter()
                .map(|p| self.program(*p))
                .find(|path| crate::build_id_of(path).as_ref() != Some(id)),
        }
    }
}

/// The `auv-supervisor` beside the executable `exe`, if it and every child executable beside
/// it carry the build identity `id`: `auv run` hands its run over to it, so that each process
/// of the run is an executable of its own, which maps only its own code.
pub fn per_process_supervisor(exe: &Path, id: &BuildId) -> Option<PathBuf> {
    let dir = exe.parent()?;
    let supervisor = dir.join(ProcessKind::Supervisor.binary());
    let programs = Programs::Directory(dir.to_path_buf());
    let complete = programs.missing().is_none() && is_executable(&supervisor);
    (complete
        && programs.other_build(id).is_none()
        && crate::build_id_of(&supervisor).as_ref() == Some(id))
    .then_some(supervisor)
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

/// A running child and a descriptor that becomes readable when it exits.
pub struct ChildProcess {
    pub kind: ProcessKind,
    child: Child,
    pidfd: OwnedFd,
    status: Option<ExitStatus>,
    /// The last line the child wrote to standard error (its own account of a failure).
    last_words: Arc<Mutex<String>>,
    forwarder: Option<std::thread::JoinHandle<()>>,
}

impl Wakeable for ChildProcess {
    fn wake_fd(&self) -> Option<BorrowedFd<'_>> {
        Some(self.pidfd.as_fd())
    }
}

impl ChildProcess {
    /// Starts `kind` in `run` and writes `config` to its standard input.
    pub fn spawn(
        programs: &Programs,
        kind: ProcessKind,
        run: &RunId,
        config: &str,
    ) -> Result<ChildProcess, String> {
        let mut command = programs.command(kind);
        command
            .args(["--run-id", run.as_str()])
            .args(["--parent-pid", &std::process::id().to_string()])
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = command.spawn().map_err(|e| e.to_string())?;
        let last_words = Arc::new(Mutex::new(String::new()));
        let forwarder = child.stderr.take().map(|stderr| {
            let last = Arc::clone(&last_words);
            std::thread::spawn(move || forward_lines(stderr, &last))
        });
        let pidfd = match auv_os::pidfd_open(child.id()) {
            Ok(fd) => fd,
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("pidfd_open: {e}"));
            }
        };
        let mut process = ChildProcess {
            kind,
            child,
            pidfd,
            status: None,
            last_words,
            forwarder,
        };
        let written = match process.child.stdin.take() {
            Some(mut stdin) => stdin.write_all(config.as_bytes()),
            None => Ok(()),
        };
        if let Err(e) = written {
            // The child died before reading its configuration; its own message says why.
            let status = process.wait_for(Duration::from_secs(1));
            return Err(format!(
                "it did not take its configuration ({e}); {}",
                process.describe_end(status)
            ));
        }
        Ok(process)
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The exit status, if the child has exited (reaps it).
    pub fn exited(&mut self) -> Option<ExitStatus> {
        if self.status.is_none() {
            self.status = self.child.try_wait().ok().flatten();
        }
        self.status
    }

    /// Whether the child has exited (reaps it).
    pub fn has_exited(&mut self) -> bool {
        self.exited().is_some()
    }

    /// Sends `signal` (`Signal::TERM`, `KILL`, `STOP`, `CONT`) unless the child has already
    /// exited.
    pub fn send_signal(&mut self, signal: Signal) {
        if self.exited().is_none() {
            // Our own child, not yet reaped: the pid is still its own (one that has just ended
            // stays a zombie until reaped, and kill(2) on it succeeds).
            let _ = kill_process(Pid::from_child(&self.child), signal);
        }
    }

    /// Waits up to `timeout` for the child to exit, without spinning.
    pub fn wait_for(&mut self, timeout: Duration) -> Option<ExitStatus> {
        if self.exited().is_none() {
            // Through a stop request: a run asked to stop waits for its children to finish
            // their files within `timeout`, not a moment less.
            let _ = crate::wait_any_through_stop(&[&*self], timeout);
        }
        self.exited()
    }

    /// How the child ended, with its last line of standard error when it failed: "exit code 2:
    /// auv-sonar: configuration on stdin: ...".
    pub fn describe_end(&mut self, status: Option<ExitStatus>) -> String {
        if status.is_some_and(|s| !s.success()) {
            // The child is gone, so its standard error is closed: the forwarder ends.
            if let Some(forwarder) = self.forwarder.take() {
                let _ = forwarder.join();
            }
        }
        let last = self
            .last_words
            .lock()
            .map(|l| l.clone())
            .unwrap_or_default();
        match (status, last.is_empty()) {
            (Some(s), false) if !s.success() => format!("{}: {last}", describe(status)),
            _ => describe(status),
        }
    }

    /// SIGTERM, then SIGKILL after `grace`; returns how it ended.
    pub fn stop(&mut self, grace: Duration) -> Option<ExitStatus> {
        self.send_signal(Signal::TERM);
        if self.wait_for(grace).is_none() {
            self.send_signal(Signal::KILL);
            return self.wait_for(grace);
        }
        self.exited()
    }
}

impl Drop for ChildProcess {
    /// A child never outlives its supervisor's handle on it.
    fn drop(&mut self) {
        if self.exited().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// Copies a child's standard error to ours, line by line, remembering the last line.
fn forward_lines(stderr: std::process::ChildStderr, last: &Mutex<String>) {
    for line in std::io::BufReader::new(stderr).lines() {
        let Ok(line) = line else { break };
        auv_console::errln!("{line}");
        if let Ok(mut l) = last.lock() {
            *l = line;
        }
    }
}

/// "exit code 3", "killed by signal 9", "still running".
pub fn describe(status: Option<ExitStatus>) -> String {
    use std::os::unix::process::ExitStatusExt;
    match status {
        None => "still running".to_string(),
        Some(s) => match (s.code(), s.signal()) {
            (Some(code), _) => format!("exit code {code}"),
            (None, Some(signal)) => format!("killed by signal {signal}"),
            _ => s.to_string(),
        },
    }
}
