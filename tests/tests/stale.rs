//! A supervisor killed with SIGKILL: its children follow it within a second, and the next run
//! starts cleanly and removes what the killed run left. Until then the real-time run's
//! supervisor holds the request that keeps idle CPUs polling, which the kernel drops with it.

use auv_tests::{leftovers, open_files, run_auv, wait_gone, Scratch, SHORT_MISSION};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

const AUV: &str = env!("CARGO_BIN_EXE_auv");

#[test]
fn children_follow_a_killed_supervisor_and_the_next_run_cleans_up() {
    let scratch = Scratch::new("stale");
    let long =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("launch/default.toml"))
            .expect("default launch file")
            .replace("clock = \"lockstep\"", "clock = \"realtime\"");
    let launch = scratch.write("long.toml", &long);
    let mut auv = Command::new(AUV)
        .arg("run")
        .arg(&launch)
        .current_dir(&scratch.path)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("auv starts");
    // The supervisor says when every child has joined, with their pids.
    let stdout = auv.stdout.take().expect("stdout");
    let started = BufReader::new(stdout)
        .lines()
        .map_while(Result::ok)
        .find(|l| l.contains(" started: "))
        .expect("a start line");
    let run_id = started
        .split_whitespace()
        .nth(2)
        .expect("run id")
        .to_string();
    let pids: Vec<u32> = started
        .split(": ")
        .nth(2)
        .expect("pids")
        .split(", ")
        .map(|p| {
            p.split_whitespace()
                .nth(1)
                .expect("pid")
                .parse()
                .expect("number")
        })
        .collect();
    assert_eq!(pids.len(), 5, "{started}");
    // Where this user may ask for it, the supervisor holds the idle-poll request for the run.
    if let Ok(bound) = auv_runtime::WakeLatencyBound::hold(0) {
        drop(bound);
        let device = Path::new(auv_runtime::CPU_WAKE_LATENCY_DEVICE);
        let files = open_files(auv.id());
        let others: Vec<_> = files
            .iter()
            .filter(|f| !f.starts_with("/dev/shm") && !f.starts_with("/tmp/iceoryx2"))
            .collect();
        assert!(
            files.iter().any(|f| f == device),
            "the supervisor of a real-time run holds {}; its files beside iceoryx2's: {others:?}",
            device.display()
        );
        assert!(
            pids.iter()
                .all(|p| !open_files(*p).iter().any(|f| f == device)),
            "only the supervisor holds it"
        );
    }
    auv.kill().expect("SIGKILL");
    auv.wait().expect("reaped");
    for pid in &pids {
        assert!(
            wait_gone(*pid, Duration::from_secs(1)),
            "child {pid} outlived its supervisor by a second"
        );
    }
    assert!(
        !leftovers(&run_id).is_empty(),
        "a killed supervisor leaves its run's files"
    );
    // The next run goes ahead with no manual step and sweeps the dead run's files away.
    let short = scratch.write("short.toml", SHORT_MISSION);
    let next = run_auv(Path::new(AUV), &short, &scratch.path);
    assert_eq!(next.code, Some(0), "{}\n{}", next.stdout, next.stderr);
    assert_eq!(leftovers(&run_id), Vec::<std::path::PathBuf>::new());
}
