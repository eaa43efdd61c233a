//! Fifty short lockstep runs back to back, half of them with the supervisor killed (SIGKILL) at
//! a seeded-random moment: every child of a killed supervisor is gone within a second of the
//! kill, every run that goes to its end first sweeps away what the killed ones left, and at
//! the end `/dev/shm` and the iceoryx2 root hold exactly what they held before, counting only
//! the files of this test's runs (run ids begin with their supervisor's pid).
//!
//! The test makes itself the subreaper of its descendants, so a killed supervisor's children
//! become its own: none can escape the count, even one started a moment before the kill.

use auv_tests::{
    all_run_files, become_subreaper, describe, files_of_supervisors, orphans, reap, wait_gone,
    Scratch, SHORT_MISSION,
};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const AUV: &str = env!("CARGO_BIN_EXE_auv");
const RUNS: usize = 50;
const KILLED: usize = 25;
/// Seed of the kill schedule; a failure names the run and its kill moment.
const SEED: u64 = 0x005e_ed0f_dead_be1f;
/// Kill moments are drawn in [0, this) after the start: the killed runs fly [`SHORT_MISSION`]
/// stretched to a 1200 m leg, many times longer than this window even in an optimised build,
/// so every moment falls inside the run, from the sweep and set-up through the children's
/// start to the mission itself.
const KILL_WINDOW: Duration = Duration::from_millis(1500);
/// How long a killed supervisor's children may outlive it.
const CHILD_GRACE: Duration = Duration::from_secs(1);

/// xorshift64*: a small, seeded, dependency-free generator for the schedule.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: usize) -> usize {
        (self.unit() * n as f64) as usize
    }
}

/// Which runs are killed: `KILLED` of the first `RUNS - 1` (the last run goes to its end, so
/// it sweeps whatever the kills before it left).
fn schedule(rng: &mut Rng) -> Vec<bool> {
    let mut order: Vec<usize> = (0..RUNS - 1).collect();
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i + 1));
    }
    let mut killed = vec![false; RUNS];
    for i in &order[..KILLED] {
        killed[*i] = true;
    }
    killed
}

#[test]
fn fifty_runs_half_killed_leave_nothing_behind() {
    become_subreaper();
    let scratch = Scratch::new("stale-runs");
    let long = scratch.write(
        "long.toml",
        &SHORT_MISSION
            .replace("[120.0, 0.0, 30.0]", "[1200.0, 0.0, 30.0]")
            .replace("time_limit_s = 120.0", "time_limit_s = 1200.0"),
    );
    // The completed runs fly a 50 m leg: quicker, the same processes and files.
    let quick = scratch.write(
        "quick.toml",
        &SHORT_MISSION.replace("[120.0, 0.0, 30.0]", "[50.0, 0.0, 30.0]"),
    );
    let before: Vec<(u32, PathBuf)> = all_run_files();
    let mut rng = Rng(SEED);
    let killed = schedule(&mut rng);
    let mut supervisors: Vec<u32> = Vec::new();
    let mut failures: Vec<String> = Vec::new();
    let mut children_seen = 0;
    let started = Instant::now();
    for (run, kill) in killed.iter().enumerate() {
        // A completed run's standard error goes into a failure message; a killed run's is
        // not read (its children would hold the pipe).
        let mut auv = Command::new(AUV)
            .arg("run")
            .arg(if *kill { &long } else { &quick })
            .current_dir(&scratch.path)
            .stdout(Stdio::null())
            .stderr(if *kill { Stdio::null() } else { Stdio::piped() })
            .spawn()
            .expect("auv starts");
        let pid = auv.id();
        supervisors.push(pid);
        if *kill {
            let moment = KILL_WINDOW.mul_f64(rng.unit());
            // Waits on the supervisor's pidfd: it must still be running at the kill moment.
            if wait_gone(pid, moment) {
                failures.push(format!(
                    "run {run}: ended before its kill at {moment:?}: {:?}",
                    auv.wait()
                ));
                continue;
            }
            auv.kill().expect("SIGKILL");
            let at = Instant::now();
            auv.wait().expect("reaped");
            // The supervisor has exited, so its children are ours now.
            for child in orphans(&[]) {
                children_seen += 1;
                let left = (at + CHILD_GRACE).saturating_duration_since(Instant::now());
                let gone = wait_gone(child, left);
                if !gone {
                    failures.push(format!(
                        "run {run} killed at {moment:?}: child {child} outlived it by {CHILD_GRACE:?}: {}",
                        describe(child)
                    ));
                }
                reap(child, !gone);
            }
        } else {
            let output = auv.wait_with_output().expect("auv ends");
            if output.status.code() != Some(0) {
                failures.push(format!(
                    "run {run}: {}: {}",
                    output.status,
                    String::from_utf8_lossy(&output.stderr)
                ));
            }
            // A run that went to its end swept every earlier run of this test away.
            let left = files_of_supervisors(&supervisors);
            let expected: Vec<PathBuf> = before
                .iter()
                .filter(|(p, _)| supervisors.contains(p))
                .map(|(_, f)| f.clone())
                .collect();
            if left != expected {
                failures.push(format!("after run {run}: left {left:?}"));
            }
        }
    }
    println!(
        "{RUNS} runs, {KILLED} killed, {children_seen} children of killed supervisors, {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let expected: Vec<PathBuf> = before
        .iter()
        .filter(|(p, _)| supervisors.contains(p))
        .map(|(_, f)| f.clone())
        .collect();
    assert_eq!(files_of_supervisors(&supervisors), expected, "files left");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
