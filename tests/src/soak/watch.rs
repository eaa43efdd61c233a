//! Watching the run's processes from `/proc`: their memory and run-queue samples, the line
//! that names them, a child started again, and the sampling loop until the supervisor ends.

use super::launch::SoakOptions;
use super::report::{MemorySample, ProcessReport};
use crate::machine::readable_within;
use std::os::fd::OwnedFd;
use std::time::Instant;

/// VmRSS, RssAnon and the run-queue time of `pid`, or `None` once it is gone.
pub(super) fn read_process(pid: u32, at_s: f64) -> Option<MemorySample> {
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
pub(super) fn parse_started(line: &str) -> Option<(String, Vec<(String, u32)>)> {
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
pub(super) fn child_of_run(run_id: &str, name: &str, known: &[u32]) -> Option<u32> {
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

/// Samples every process in `processes` once per sample period from `origin` on, until
/// `ended` (the supervisor's pidfd) is readable; a child of run `run_id` that is gone and
/// started again is added and watched from then on.
pub(super) fn watch(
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
