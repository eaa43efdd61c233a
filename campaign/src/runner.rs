//! Running a campaign's runs: [`run_all`] flies each [`RunSpec`] as a real run (`auv run` in
//! the run's own folder, as a user would), `jobs` at a time, and writes each run's
//! [`RunResult`] as it ends. The IO of a campaign lives here; the rest of the crate computes.
//!
//! # Files
//!
//! `OUT/runs/NAME/`: the run's `launch.toml`, its standard output and error, and `logs/` (the
//! MCAP log, summary and timing report of `auv run`). `OUT/results/NAME.json`: the result,
//! written when the run ends (atomically: a run is either done or not). A result whose launch
//! hash is that of the planned run is not run again, so a stopped campaign resumes where it
//! stopped. Logs are deleted once a run's result is written unless it failed or all are kept.
//!
//! # Stopping
//!
//! Each `auv run` is started in a process group of its own, so a Ctrl-C at the terminal
//! reaches only the campaign. When `stop()` turns true no run is started any more; the runs in
//! flight get SIGTERM (the supervisor stops its children and removes its iceoryx2 files), and
//! their folders are removed: a run that did not end has no result.
//!
//! # In-process
//!
//! With [`RunnerOptions::in_process`], each run is flown by [`crate::inprocess::fly`] in a
//! thread of the campaign instead: no run folder, no log, the same result file. A failed run's
//! launch file is written as always, so it can be flown for real.

use std::collections::{BTreeMap, VecDeque};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

use thiserror::Error;

use auv_analysis::Summary;

use crate::plan::{RunSpec, RUN_LOG_DIR};
use crate::result::{Avoidability, RunResult};
use crate::spec::KeepLogs;

/// How often the campaign looks at its stop flag while runs are in flight.
const POLL: Duration = Duration::from_millis(50);

/// Why a campaign could not run.
#[derive(Debug, Error)]
pub enum RunnerError {
    /// A file or folder of the campaign could not be written or read.
    #[error("{}: {reason}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// A run could not be flown in-process.
    #[error("run {run} in-process: {source}")]
    InProcess {
        /// The run's name.
        run: String,
        /// Why.
        source: crate::inprocess::InProcessError,
    },
    /// `auv run` could not be started.
    #[error("starting {}: {reason}", program.display())]
    Spawn {
        /// The executable.
        program: PathBuf,
        /// Why.
        reason: String,
    },
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunnerError + '_ {
    move |e| RunnerError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// Where and how the runs go.
#[derive(Debug, Clone)]
pub struct RunnerOptions {
    /// The campaign's output folder.
    pub out: PathBuf,
    /// The `auv` executable.
    pub auv: PathBuf,
    /// Runs at once.
    pub jobs: usize,
    /// Which runs keep their logs.
    pub keep_logs: KeepLogs,
    /// Fly each run inside this process ([`crate::inprocess`]), not through `auv run`.
    pub in_process: bool,
}

/// The folder of run `name`.
pub fn run_dir(out: &Path, name: &str) -> PathBuf {
    out.join("runs").join(name)
}

/// The result file of run `name`.
pub fn result_path(out: &Path, name: &str) -> PathBuf {
    out.join("results").join(format!("{name}.json"))
}

/// The launch file of failed run `name`, which flies it again.
pub fn failure_path(out: &Path, name: &str) -> PathBuf {
    out.join("failures").join(format!("{name}.toml"))
}

/// The results already in `out` for `runs` (same name and launch hash), by index.
pub fn existing_results(out: &Path, runs: &[RunSpec]) -> BTreeMap<usize, RunResult> {
    runs.iter()
        .filter_map(|spec| {
            let text = std::fs::read_to_string(result_path(out, &spec.name)).ok()?;
            let result: RunResult = serde_json::from_str(&text).ok()?;
            (result.launch_hash == spec.launch_hash && result.index == spec.index)
                .then_some((spec.index, result))
        })
        .collect()
}

/// What the campaign's progress callback is told.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Runs with a result (reused or new).
    pub done: usize,
    /// Runs in all.
    pub total: usize,
    /// Failed runs among the done.
    pub failed: usize,
}

/// How [`run_all`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// Every run has a result.
    Complete,
    /// Stopped before; the same command resumes.
    Stopped,
}

/// Writes `text` to `path` through a temporary file and a rename.
fn write_atomically(path: &Path, text: &str) -> Result<(), RunnerError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// The summary `auv run` wrote into the run's log folder, if any.
fn read_summary(dir: &Path) -> Option<Summary> {
    let logs = dir.join(RUN_LOG_DIR);
    let entry = std::fs::read_dir(&logs)
        .ok()?
        .flatten()
        .find(|e| e.file_name().to_string_lossy().ends_with(".summary.json"))?;
    let text = std::fs::read_to_string(entry.path()).ok()?;
    serde_json::from_str(&text).ok()
}

/// Removes the MCAP logs of a run folder.
fn remove_logs(dir: &Path) {
    if let Ok(entries) = std::fs::read_dir(dir.join(RUN_LOG_DIR)) {
        for e in entries.flatten() {
            if e.file_name().to_string_lossy().ends_with(".mcap") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// Sends SIGTERM to process `pid`.
fn terminate(pid: u32) {
    use rustix::process::{kill_process, Pid, Signal};
    if let Some(pid) = i32::try_from(pid).ok().and_then(Pid::from_raw) {
        let _ = kill_process(pid, Signal::TERM);
    }
}

/// What a run that ended left: its exit code (`None`: killed by a signal), its summary (if it
/// wrote one) and its wall time, s.
type Flown = (Option<i32>, Option<Summary>, f64);

/// One run flown in this process.
fn fly_in_process(spec: &RunSpec) -> Result<Option<Flown>, RunnerError> {
    let started = Instant::now();
    let path = Path::new("launch.toml");
    let (code, summary) = crate::inprocess::fly(path, &spec.launch_text).map_err(|source| {
        RunnerError::InProcess {
            run: spec.name.clone(),
            source,
        }
    })?;
    Ok(Some((
        Some(code),
        Some(summary),
        started.elapsed().as_secs_f64(),
    )))
}

/// One run: start `auv run`, wait, read what it wrote; `None` when the campaign was stopped.
fn fly(
    spec: &RunSpec,
    options: &RunnerOptions,
    running: &Mutex<BTreeMap<usize, u32>>,
    stopped: &AtomicBool,
) -> Result<Option<Flown>, RunnerError> {
    let dir = run_dir(&options.out, &spec.name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(io(&dir))?;
    }
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    let launch = dir.join("launch.toml");
    std::fs::write(&launch, &spec.launch_text).map_err(io(&launch))?;
    let stdout = std::fs::File::create(dir.join("stdout.txt")).map_err(io(&dir))?;
    let stderr = std::fs::File::create(dir.join("stderr.txt")).map_err(io(&dir))?;
    let started = Instant::now();
    let mut child = {
        // Registered under the lock, so a stop either sees the child or it never starts.
        let mut running = running.lock().unwrap_or_else(|e| e.into_inner());
        if stopped.load(Ordering::SeqCst) {
            drop(running);
            let _ = std::fs::remove_dir_all(&dir);
            return Ok(None);
        }
        let child = Command::new(&options.auv)
            .arg("run")
            .arg("launch.toml")
            .current_dir(&dir)
            .stdin(Stdio::null())
            .stdout(stdout)
            .stderr(stderr)
            .process_group(0)
            .spawn()
            .map_err(|e| RunnerError::Spawn {
                program: options.auv.clone(),
                reason: e.to_string(),
            })?;
        running.insert(spec.index, child.id());
        child
    };
    let status = child.wait();
    running
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .remove(&spec.index);
    let status = status.map_err(io(&dir))?;
    let wall_s = started.elapsed().as_secs_f64();
    if stopped.load(Ordering::SeqCst) {
        let _ = std::fs::remove_dir_all(&dir);
        return Ok(None);
    }
    Ok(Some((status.code(), read_summary(&dir), wall_s)))
}

/// Runs every run of `runs` that `done` has no result for, `options.jobs` at a time; calls
/// `assess` for each run's avoidability and vehicle radius, `progress` after each run, and
/// `stop` every [`POLL`] to know whether to stop. Returns every result (reused and new) in
/// run order and how it ended.
pub fn run_all(
    runs: &[RunSpec],
    mut done: BTreeMap<usize, RunResult>,
    options: &RunnerOptions,
    assess: &(dyn Fn(&RunSpec) -> (Option<Avoidability>, f64) + Sync),
    stop: &dyn Fn() -> bool,
    progress: &mut dyn FnMut(Progress),
) -> Result<(Vec<RunResult>, Ended), RunnerError> {
    for folder in ["runs", "results", "failures"] {
        let path = options.out.join(folder);
        std::fs::create_dir_all(&path).map_err(io(&path))?;
    }
    let queue: Mutex<VecDeque<&RunSpec>> = Mutex::new(
        runs.iter()
            .filter(|r| !done.contains_key(&r.index))
            .collect(),
    );
    let running: Mutex<BTreeMap<usize, u32>> = Mutex::new(BTreeMap::new());
    let stopped = AtomicBool::new(false);
    let total = runs.len();
    let report = |done: &BTreeMap<usize, RunResult>, progress: &mut dyn FnMut(Progress)| {
        progress(Progress {
            done: done.len(),
            total,
            failed: done.values().filter(|r| r.failed()).count(),
        })
    };
    report(&done, progress);
    let (tx, rx) = mpsc::channel::<Result<RunResult, RunnerError>>();
    let first_error: Arc<Mutex<Option<RunnerError>>> = Arc::new(Mutex::new(None));
    std::thread::scope(|scope| {
        for _ in 0..options.jobs.max(1) {
            let tx = tx.clone();
            let (queue, running, stopped) = (&queue, &running, &stopped);
            scope.spawn(move || loop {
                if stopped.load(Ordering::SeqCst) {
                    return;
                }
                let next = queue.lock().unwrap_or_else(|e| e.into_inner()).pop_front();
                let Some(spec) = next else { return };
                let flown = if options.in_process {
                    fly_in_process(spec)
                } else {
                    fly(spec, options, running, stopped)
                };
                let outcome = flown.and_then(|flown| {
                    let Some((code, summary, wall_s)) = flown else {
                        return Ok(None);
                    };
                    let (avoidability, vehicle_radius_m) = assess(spec);
                    let result = RunResult::new(
                        spec,
                        code,
                        summary.as_ref(),
                        avoidability,
                        vehicle_radius_m,
                        wall_s,
                    );
                    finish(spec, &result, options)?;
                    Ok(Some(result))
                });
                match outcome {
                    Ok(Some(result)) => {
                        if tx.send(Ok(result)).is_err() {
                            return;
                        }
                    }
                    Ok(None) => return,
                    Err(e) => {
                        stopped.store(true, Ordering::SeqCst);
                        let _ = tx.send(Err(e));
                        return;
                    }
                }
            });
        }
        drop(tx);
        loop {
            match rx.recv_timeout(POLL) {
                Ok(Ok(result)) => {
                    done.insert(result.index, result);
                    report(&done, progress);
                }
                Ok(Err(e)) => {
                    first_error
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .get_or_insert(e);
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            if stop() && !stopped.swap(true, Ordering::SeqCst) {
                for pid in running.lock().unwrap_or_else(|e| e.into_inner()).values() {
                    terminate(*pid);
                }
            }
        }
    });
    if let Some(e) = first_error.lock().unwrap_or_else(|p| p.into_inner()).take() {
        return Err(e);
    }
    let ended = if done.len() == total {
        Ended::Complete
    } else {
        Ended::Stopped
    };
    Ok((done.into_values().collect(), ended))
}

/// Writes a finished run's result (and, when it failed, its launch file under `failures/`)
/// and deletes its log unless it is kept.
fn finish(spec: &RunSpec, result: &RunResult, options: &RunnerOptions) -> Result<(), RunnerError> {
    let dir = run_dir(&options.out, &spec.name);
    let keep = match options.keep_logs {
        KeepLogs::All => true,
        KeepLogs::Failures => result.failed(),
        KeepLogs::None => false,
    };
    if !keep {
        remove_logs(&dir);
    }
    if result.failed() {
        let path = failure_path(&options.out, &spec.name);
        let header: String = std::iter::once(format!(
            "# Run {} of a campaign ({}): it failed, and this launch file flies it again:\n#   auv run {}\n",
            spec.name,
            spec.label(),
            path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        ))
        .chain(result.failures.iter().map(|f| format!("# - {f}\n")))
        .collect();
        write_atomically(&path, &format!("{header}\n{}", spec.launch_text))?;
    }
    let json = serde_json::to_string_pretty(result).map_err(|e| RunnerError::Io {
        path: result_path(&options.out, &spec.name),
        reason: e.to_string(),
    })?;
    write_atomically(&result_path(&options.out, &spec.name), &json)
}
