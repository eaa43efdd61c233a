//! A supervisor killed with SIGKILL: its children follow it within a second, and the next run
//! starts cleanly and removes what the killed run left. Until then the real-time run's
//! supervisor holds the request that keeps idle CPUs polling, which the kernel drops with it.

use auv_tests::{
    leftovers, open_files, run_auv, start_long_run, wait_gone, Scratch, StartedRun, SHORT_MISSION,
};
use std::path::Path;
use std::time::Duration;

const AUV: &str = env!("CARGO_BIN_EXE_auv");

#[test]
fn children_follow_a_killed_supervisor_and_the_next_run_cleans_up() {
    let scratch = Scratch::new("stale");
    let StartedRun {
        supervisor: mut auv,
        run_id,
        pids,
        ..
    } = start_long_run(Path::new(AUV), &scratch);
    assert_eq!(pids.len(), 5, "{pids:?}");
    // Where this user may ask for it, the supervisor holds the idle-poll request for the run.
    if let Ok(bound) = auv_runtime::WakeLatencyBound::hold(0) {
        drop(bound);
        let device = Path::new(auv_runtime::CPU_WAKE_LATENCY_DEVICE);
        let files = open_files(auv.id());
        let root = auv_runtime::iceoryx_root();
        let others: Vec<_> = files
            .iter()
            .filter(|f| !f.starts_with("/dev/shm") && !f.starts_with(&root))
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

/// A process of the stack started by hand for a run that does not exist (none of this user's
/// supervisors claimed it, or its supervisor is gone) exits 2 at once, reads no configuration
/// and leaves no iceoryx2 file.
#[test]
fn a_child_started_by_hand_for_no_run_exits_2_and_leaves_nothing() {
    for (process, run_id) in [
        ("planner", format!("no-such-run-{}", std::process::id())),
        ("logger", format!("no-such-run-{}-b", std::process::id())),
    ] {
        // Standard input stays open and empty of a configuration: the child must not wait on it.
        let mut child = std::process::Command::new(AUV)
            .args(["child", process, "--run-id", &run_id])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("child starts");
        let stdin = child.stdin.take();
        let out = child.wait_with_output().expect("child ends");
        drop(stdin);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{process}: {stderr}");
        assert!(stderr.contains(&run_id), "{process}: {stderr}");
        assert_eq!(
            leftovers(&run_id),
            Vec::<std::path::PathBuf>::new(),
            "{process}"
        );
    }
}
