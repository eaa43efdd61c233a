//! The runtime against real iceoryx2 services, inside one process.

use super::*;
use ipc_types::{FinCommand, Header, ProcessKind, RunControl, Topic};
use std::time::Duration;

fn thread_cpu_ns() -> u64 {
    let ts = rustix::time::clock_gettime(rustix::time::ClockId::ThreadCPUTime);
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// A run of its own with one publishing and one subscribing node; removed afterwards.
struct TestRun {
    run: RunId,
}

impl TestRun {
    fn new(name: &str) -> TestRun {
        TestRun {
            run: RunId::new(&format!("rt-{name}-{}", std::process::id())).expect("id"),
        }
    }
}

impl Drop for TestRun {
    fn drop(&mut self) {
        let _ = cleanup_run(&self.run);
    }
}

/// Publishes `samples` on a fresh topic and checks what the reader gets: (valid received,
/// rejected, cycle of the newest).
fn check(name: &str, samples: &[FinCommand], expected: (u64, u64, Option<u64>)) {
    let test = TestRun::new(name);
    let writer = Node::new(ProcessKind::Autopilot, &test.run).expect("node");
    let reader = Node::new(ProcessKind::Plant, &test.run).expect("node");
    let output = writer.publisher::<FinCommand>().expect("publisher");
    let mut input = reader.subscriber::<FinCommand>().expect("subscriber");
    for sample in samples {
        output.publish(sample).expect("publish");
    }
    if !samples.is_empty() {
        assert_eq!(
            wait_any(&[&input], Some(Duration::from_secs(5))).expect("wait"),
            WaitOutcome::Woken
        );
    }
    input.refresh().expect("refresh");
    assert_eq!(
        (
            input.received(),
            input.rejected(),
            input.latest().map(|s| s.header.cycle)
        ),
        expected,
        "{name}"
    );
    if let Some(latest) = input.latest() {
        assert!(latest.header.publish_ns > 0, "publish stamp set");
    }
}

fn fin(cycle: u64, rudder_cmd_rad: f64) -> FinCommand {
    FinCommand {
        header: Header::new(cycle, cycle as f64 * 0.02),
        rudder_cmd_rad,
        ..FinCommand::default()
    }
}

#[test]
fn samples_arrive_in_order_and_bad_ones_are_refused() {
    check("none", &[], (0, 0, None));
    check(
        "three",
        &[fin(0, 0.1), fin(1, 0.2), fin(2, -0.1)],
        (3, 0, Some(2)),
    );
    check(
        "nan",
        &[fin(0, 0.1), fin(1, f64::NAN), fin(2, 5.0)],
        (1, 2, Some(0)),
    );
}

#[test]
fn a_second_publisher_is_refused() {
    let test = TestRun::new("second");
    let a = Node::new(ProcessKind::Autopilot, &test.run).expect("node");
    let b = Node::new(ProcessKind::Planner, &test.run).expect("node");
    let _first = a.publisher::<FinCommand>().expect("first publisher");
    assert!(
        b.publisher::<FinCommand>().is_err(),
        "a second publisher must be refused"
    );
}

#[test]
fn waiting_uses_no_cpu_and_runs_are_isolated() {
    let here = TestRun::new("idle");
    let there = TestRun::new("other");
    let reader = Node::new(ProcessKind::Plant, &here.run).expect("node");
    let other = Node::new(ProcessKind::Supervisor, &there.run).expect("node");
    let input = reader.subscriber::<RunControl>().expect("subscriber");
    // A sample in another run does not wake this one.
    let output = other.publisher::<RunControl>().expect("publisher");
    output.publish(&RunControl::default()).expect("publish");
    let before = thread_cpu_ns();
    let wait = Duration::from_millis(200);
    assert_eq!(
        wait_any(&[&input], Some(wait)).expect("wait"),
        WaitOutcome::Timeout
    );
    let used = thread_cpu_ns() - before;
    // A spinning wait would burn the whole 200 ms; a sleeping one a few microseconds.
    assert!(used < 10_000_000, "waiting used {used} ns of CPU in 200 ms");
}

#[test]
fn cleanup_removes_every_file_of_a_run() {
    let test = TestRun::new("cleanup");
    {
        let node = Node::new(ProcessKind::Supervisor, &test.run).expect("node");
        let mut services = Services::default();
        node.create_topic::<RunControl>(&mut services)
            .expect("topic");
        assert_eq!(services.missing().len(), 1, "nobody joined yet");
        let _output = node.publisher::<RunControl>().expect("publisher");
        // Leak the node's resources as a killed process would.
        std::mem::forget(node);
    }
    let shm_before = std::fs::read_dir("/dev/shm")
        .expect("shm")
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with(&test.run.prefix())
        })
        .count();
    assert!(shm_before > 0, "the run created shared memory");
    let report = cleanup_run(&test.run).expect("cleanup");
    assert_eq!(report.shm_files, shm_before);
    let after = std::fs::read_dir("/dev/shm")
        .expect("shm")
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with(&test.run.prefix())
        })
        .count();
    assert_eq!(after, 0);
    assert!(!test.run.root().exists());
    assert_eq!(RunControl::NAME, "auv/run_control");
}
