//! The decisions of an observer (`ObserverPasses`), pass by pass, without inputs or a clock:
//! how long it sleeps between passes, when a backlog makes it read on at once, and how a stop
//! ends it, with a drain of what is queued or without. One `check` helper fed a table of steps.

use auv_runtime::{observer_behind, Observed, ObserverPass, ObserverPasses, ObserverStep};
use std::time::Duration;

/// One step: what the observer saw, whether a stop has been requested, its sleep limit (ms),
/// and what it should do.
type Step = (Observed, bool, u64, ObserverStep);

fn check(name: &str, poll_ms: Option<u64>, drain_on_stop: bool, steps: &[Step]) {
    let mut passes = ObserverPasses::new(poll_ms.map(Duration::from_millis), drain_on_stop);
    for (i, (observed, stop, limit_ms, expect)) in steps.iter().enumerate() {
        let got = passes.next(*observed, *stop, Duration::from_millis(*limit_ms));
        assert_eq!(got, *expect, "{name}: step {i}");
    }
}

/// The fewest cycles in one pass that put an observer behind.
fn backlog() -> usize {
    (1..1_000)
        .find(|n| observer_behind(*n))
        .expect("some backlog is one")
}

fn read(samples: usize, cycles: usize) -> Observed {
    Observed::Pass(ObserverPass { samples, cycles })
}

fn sleep(ms: u64) -> ObserverStep {
    ObserverStep::Sleep(Duration::from_millis(ms))
}

const READ: ObserverStep = ObserverStep::Read;
const FINISH: ObserverStep = ObserverStep::Finish;

#[test]
fn an_observer_that_keeps_up_sleeps_for_its_poll_or_less() {
    check(
        "polled",
        Some(1),
        true,
        &[
            (read(12, 2), false, 1_000, sleep(1)),
            // Its next flush is due sooner than the poll.
            (read(0, 0), false, 0, sleep(0)),
            (read(backlog() * 6, backlog() - 1), false, 1_000, sleep(1)),
        ],
    );
    check(
        "woken by its inputs",
        None,
        true,
        &[(read(12, 2), false, 700, sleep(700))],
    );
}

#[test]
fn a_backlog_is_read_at_once_unless_a_stop_has_come() {
    check(
        "behind",
        Some(1),
        true,
        &[
            (read(backlog() * 6, backlog()), false, 1_000, READ),
            (read(backlog() * 6, backlog() * 2), false, 1_000, READ),
            (read(6, 1), false, 1_000, sleep(1)),
        ],
    );
    check(
        "behind, then stopped",
        Some(1),
        false,
        &[(read(backlog() * 6, backlog()), true, 1_000, FINISH)],
    );
}

#[test]
fn a_stop_drains_what_is_queued_then_ends_the_observation() {
    check(
        "stop seen after a pass",
        Some(1),
        true,
        &[
            (read(6, 1), true, 1_000, READ),
            // Draining: a backlog or not, passes go on until one reads nothing.
            (read(backlog() * 6, backlog()), true, 1_000, READ),
            (read(1, 0), true, 1_000, READ),
            (read(0, 0), true, 1_000, FINISH),
        ],
    );
    check(
        "stop ending a sleep",
        Some(1),
        true,
        &[
            (read(6, 1), false, 1_000, sleep(1)),
            (Observed::Stop, true, 1_000, READ),
            (read(0, 0), true, 1_000, FINISH),
        ],
    );
    check(
        "without a drain",
        Some(1),
        false,
        &[
            (read(6, 1), false, 1_000, sleep(1)),
            (Observed::Stop, true, 1_000, FINISH),
        ],
    );
    check(
        "without a drain, stop seen after a pass",
        Some(1),
        false,
        &[(read(6, 1), true, 1_000, FINISH)],
    );
}
