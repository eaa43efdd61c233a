//! `Taps` against real iceoryx2 services inside one process: every topic instance but the
//! reader's own is opened, in the order of `ipc_types::for_each_topic`, and a drain hands every
//! queued sample on, topic after topic. One `check` helper fed a table of runs.

use auv_runtime::{cleanup_run, Node, RunId, RuntimeError, TapSink, Taps};
use ipc_types::{Header, NavState, ProcessKind, StageTiming, Topic};

/// What the taps told the sink: the instances opened, and each sample as (instance, cycle).
#[derive(Default)]
struct Seen {
    opened: Vec<String>,
    samples: Vec<(String, u64)>,
}

impl TapSink for Seen {
    type Error = RuntimeError;

    fn open<T: Topic>(&mut self, name: &str) -> Result<usize, RuntimeError> {
        self.opened.push(name.to_string());
        Ok(self.opened.len() - 1)
    }

    fn sample<T: Topic>(&mut self, key: usize, sample: &T) -> Result<(), RuntimeError> {
        let name = self.opened[key].clone();
        self.samples.push((name, sample.header().cycle));
        Ok(())
    }
}

/// A run of its own, removed afterwards.
struct TestRun(RunId);

impl Drop for TestRun {
    fn drop(&mut self) {
        let _ = cleanup_run(&self.0);
    }
}

/// The plant publishes its timing of `timings`, then the navigation states of `navs` (cycles);
/// the logger's taps must hand on `expected` (instance, cycle), in that order.
fn check(name: &str, navs: &[u64], timings: &[u64], expected: &[(&str, u64)]) {
    let run = TestRun(RunId::new(&format!("rt-taps-{name}-{}", std::process::id())).expect("id"));
    let plant = Node::new(ProcessKind::Plant, &run.0).expect("node");
    let logger = Node::new(ProcessKind::Logger, &run.0).expect("node");
    let nav_out = plant.publisher::<NavState>().expect("publisher");
    let timing_out = plant.publisher::<StageTiming>().expect("publisher");
    let mut seen = Seen::default();
    let mut taps = Taps::open(&logger, &mut seen).expect("taps");
    let own = StageTiming::service_name(ProcessKind::Logger);
    assert!(!seen.opened.contains(&own), "{name}: {:?}", seen.opened);
    assert!(
        seen.opened
            .contains(&StageTiming::service_name(ProcessKind::Plant)),
        "{name}: {:?}",
        seen.opened
    );
    assert_eq!(
        seen.opened[0],
        NavState::NAME,
        "{name}: in the order of the topics"
    );
    assert_eq!(taps.wakeables().len(), seen.opened.len(), "{name}");
    for &k in timings {
        let timing = StageTiming {
            header: Header::new(k, k as f64 * 0.02),
            process: ProcessKind::Plant as u32,
            ..StageTiming::default()
        };
        timing_out.publish_timing(&timing).expect("publish");
    }
    for &k in navs {
        let nav = NavState {
            header: Header::new(k, k as f64 * 0.02),
            ..NavState::default()
        };
        nav_out.publish(&nav).expect("publish");
    }
    let count = taps.drain(&mut seen).expect("drain");
    let got: Vec<(&str, u64)> = seen.samples.iter().map(|(n, k)| (n.as_str(), *k)).collect();
    assert_eq!(got, expected, "{name}");
    assert_eq!(count, expected.len(), "{name}: count");
    assert_eq!(taps.drain(&mut seen).expect("drain"), 0, "{name}: drained");
}

#[test]
fn taps_read_every_instance_but_their_own_topic_after_topic() {
    check("none", &[], &[], &[]);
    let plant_timing = StageTiming::service_name(ProcessKind::Plant);
    let timing = plant_timing.as_str();
    check(
        "both",
        &[0, 1],
        &[0],
        // The timing was published first but comes after the navigation states: topic order.
        &[(NavState::NAME, 0), (NavState::NAME, 1), (timing, 0)],
    );
}
