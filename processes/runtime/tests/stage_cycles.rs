//! The decisions of a two-input stage (`StageCycles`), cycle by cycle, without topics or a
//! clock: when a cycle is computed, when its second input is held, when the stage sleeps and
//! for how long, and what a late stage skips. One `check` helper fed a table of steps.

use auv_runtime::{StageCycles, StageInputs, StageStep};
use ipc_types::Header;
use std::time::Duration;

const MS: u64 = 1_000_000;
const TIMEOUT: Duration = Duration::from_millis(5);

/// A header of cycle `k` published at `ms`.
fn at(k: u64, ms: u64) -> Option<Header> {
    Some(Header {
        cycle: k,
        sim_time_s: k as f64 * 0.02,
        publish_ns: ms * MS,
    })
}

/// One step: the inputs, the time (ms), what the stage should do; a computed cycle is recorded
/// with the cycles it skipped.
struct Step {
    inputs: StageInputs,
    now_ms: u64,
    expect: StageStep,
    skipped: Option<u64>,
}

fn inputs(first: Option<Header>, second: Option<Header>) -> StageInputs {
    StageInputs {
        first,
        second,
        ..StageInputs::default()
    }
}

fn wait(timeout_ms: Option<u64>, wake_on_first: bool) -> StageStep {
    StageStep::Wait {
        timeout: timeout_ms.map(Duration::from_millis),
        wake_on_first,
    }
}

const COMPUTE: StageStep = StageStep::Compute { held: false };
const HELD: StageStep = StageStep::Compute { held: true };

fn check(name: &str, period: Option<Duration>, steps: &[Step]) {
    let mut cycles = StageCycles::default();
    for (i, step) in steps.iter().enumerate() {
        let got = cycles.next(&step.inputs, step.now_ms * MS, TIMEOUT, period);
        assert_eq!(got, step.expect, "{name}: step {i}");
        if let StageStep::Compute { .. } = got {
            let k = step.inputs.first.expect("a first input").cycle;
            assert_eq!(
                Some(cycles.computed(k)),
                step.skipped,
                "{name}: step {i} skipped"
            );
        }
    }
}

fn step(inputs: StageInputs, now_ms: u64, expect: StageStep, skipped: Option<u64>) -> Step {
    Step {
        inputs,
        now_ms,
        expect,
        skipped,
    }
}

#[test]
fn a_cycle_is_computed_once_both_inputs_of_it_are_there() {
    check(
        "lockstep",
        None,
        &[
            // Nothing yet: wait for the second input, no timeout (nothing to fall back on).
            step(inputs(None, None), 0, wait(None, false), None),
            step(inputs(at(0, 1), None), 1, wait(None, false), None),
            step(inputs(at(0, 1), at(0, 2)), 2, COMPUTE, Some(0)),
            // Computed: cycle 0 is not computed again.
            step(inputs(at(0, 1), at(0, 2)), 3, wait(Some(5), false), None),
            step(inputs(at(1, 21), at(0, 2)), 22, wait(Some(4), false), None),
            step(inputs(at(1, 21), at(1, 23)), 23, COMPUTE, Some(0)),
        ],
    );
}

#[test]
fn a_late_refused_or_dropped_second_input_is_held() {
    let refused = StageInputs {
        second_refused: Some(1),
        ..inputs(at(1, 20), at(0, 2))
    };
    let dropped = StageInputs {
        second_dropped: Some(1),
        ..inputs(at(1, 20), at(0, 2))
    };
    let computed_zero = || step(inputs(at(0, 0), at(0, 1)), 1, COMPUTE, Some(0));
    check(
        "late",
        None,
        &[
            computed_zero(),
            step(inputs(at(1, 20), at(0, 1)), 22, wait(Some(3), false), None),
            step(inputs(at(1, 20), at(0, 1)), 24, wait(Some(1), false), None),
            // The timeout counts from the first input's publish stamp.
            step(inputs(at(1, 20), at(0, 1)), 25, HELD, Some(0)),
        ],
    );
    check(
        "refused",
        None,
        &[computed_zero(), step(refused, 21, HELD, Some(0))],
    );
    check(
        "dropped",
        None,
        &[computed_zero(), step(dropped, 21, HELD, Some(0))],
    );
}

#[test]
fn a_stage_that_falls_behind_skips_to_the_newest_cycle() {
    check(
        "behind",
        None,
        &[
            step(inputs(at(0, 0), at(0, 1)), 1, COMPUTE, Some(0)),
            // It slept through cycles 1 to 3: it computes cycle 4 and says it skipped three.
            step(inputs(at(4, 80), at(4, 81)), 82, COMPUTE, Some(3)),
        ],
    );
}

#[test]
fn a_second_input_ahead_of_the_first_makes_the_first_worth_a_wake_up() {
    check(
        "ahead",
        None,
        &[
            step(inputs(None, at(0, 1)), 1, wait(Some(5), true), None),
            step(inputs(at(0, 1), at(1, 21)), 22, HELD, Some(0)),
            step(inputs(at(0, 1), at(1, 21)), 23, wait(Some(5), true), None),
            // A first input without a publish stamp counts from when it was seen.
            step(inputs(at(1, 0), at(1, 21)), 30, COMPUTE, Some(0)),
            step(inputs(at(2, 0), at(1, 21)), 31, wait(Some(5), false), None),
            step(inputs(at(2, 0), at(1, 21)), 35, wait(Some(1), false), None),
            step(inputs(at(2, 0), at(1, 21)), 36, HELD, Some(0)),
        ],
    );
}

#[test]
fn in_real_time_the_stage_sleeps_until_the_next_cycle_is_due_and_overdue() {
    // 20 ms a cycle: after cycle 0 (first input published at 0 ms) the next is due at 20 ms;
    // only one later than that by the input timeout needs a look.
    check(
        "real time",
        Some(Duration::from_millis(20)),
        &[
            step(inputs(at(0, 0), at(0, 1)), 2, COMPUTE, Some(0)),
            step(inputs(at(0, 0), at(0, 1)), 3, wait(Some(22), false), None),
            // Past the due time: the input timeout at least.
            step(inputs(at(0, 0), at(0, 1)), 40, wait(Some(5), false), None),
        ],
    );
}
