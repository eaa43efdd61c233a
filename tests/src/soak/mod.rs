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
use auv_analysis::{Summary, TimingSummary};
use auv_runtime::monotonic_ns;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Instant;

mod display;
mod launch;
mod misses;
mod probe;
mod report;
mod watch;

pub use launch::{fig17_launch, soak_launch, SoakError, SoakOptions};
pub use probe::STALL_NS;
pub use report::{
    anon_growth_allowed_kb, CpuReport, MachineReport, MemorySample, MissReport, ProcessReport,
    SoakReport, CHUNK_INDEX_BYTES, NOISE_KB, TIMING_HISTOGRAMS,
};

use launch::START_TIMEOUT;
use misses::{misses_of, read_logs, Slacks};
use probe::{cpu_of, steal_ms, Probe};
use watch::{parse_started, watch};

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

/// The path after `  LABEL  ` on a line of the run's summary, relative to `dir`.
fn paths_after(stdout: &str, label: &str, dir: &Path) -> Vec<PathBuf> {
    stdout
        .lines()
        .filter_map(|l| l.trim().strip_prefix(label))
        .filter(|rest| rest.starts_with(' '))
        .map(|p| dir.join(p.trim()))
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
    use super::probe::Stall;
    use super::*;
    use ipc_types::event_kind;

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
