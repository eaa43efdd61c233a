//! The decisions of a run's clock (`ClockCycles`), cycle by cycle, without topics or a clock:
//! when the supervisor's order lets a cycle open and at which tick, when an open cycle closes
//! with its command or without it, the safe state of an abort, and the end of the run. One
//! `check` helper fed a table of steps.

use auv_runtime::{ClockCycles, ClockInputs, ClockPace, ClockStep, ClockWait};
use ipc_types::RunControl;

const MS: u64 = 1_000_000;
/// Fifty cycles a second, the command due 10 ms after each tick.
const REAL_TIME: ClockPace = ClockPace::RealTime {
    period_ns: 20 * MS,
    deadline_ns: 10 * MS,
};

/// The supervisor's order: started or not, the run held after cycle `until`, aborted or not.
fn order(started: bool, until: u64, aborted: bool) -> Option<RunControl> {
    Some(RunControl {
        started: u32::from(started),
        aborted: u32::from(aborted),
        run_until_cycle: until,
        ..RunControl::default()
    })
}

/// Started, and held nowhere.
fn go() -> Option<RunControl> {
    order(true, u64::MAX, false)
}

/// The order and the cycle of the newest command.
fn seen(order: Option<RunControl>, command: Option<u64>) -> ClockInputs {
    ClockInputs {
        order,
        command,
        ..ClockInputs::default()
    }
}

/// One step: what the clock knows, the time (ms), what it should do, and whether the stage
/// then says the cycle ended the run.
struct Step {
    inputs: ClockInputs,
    now_ms: u64,
    expect: ClockStep,
    ends_run: bool,
}

fn step(inputs: ClockInputs, now_ms: u64, expect: ClockStep) -> Step {
    Step {
        inputs,
        now_ms,
        expect,
        ends_run: false,
    }
}

fn publish(k: u64) -> ClockStep {
    ClockStep::Publish { k, at_ns: None }
}

fn publish_at(k: u64, tick_ms: u64) -> ClockStep {
    ClockStep::Publish {
        k,
        at_ns: Some(tick_ms * MS),
    }
}

fn advance(k: u64, command: bool) -> ClockStep {
    ClockStep::Advance { k, command }
}

const WAIT_ORDERS: ClockStep = ClockStep::Wait {
    on: ClockWait::Orders,
    until_ns: None,
};

fn wait_command(until_ms: Option<u64>) -> ClockStep {
    ClockStep::Wait {
        on: ClockWait::Command,
        until_ns: until_ms.map(|ms| ms * MS),
    }
}

fn check(name: &str, pace: ClockPace, cycles: std::ops::Range<u64>, steps: &[Step]) {
    let mut clock = ClockCycles::new(pace, cycles.start, cycles.end);
    for (i, step) in steps.iter().enumerate() {
        let got = clock.next(&step.inputs, step.now_ms * MS);
        assert_eq!(got, step.expect, "{name}: step {i}");
        if step.ends_run {
            clock.end_run();
        }
    }
}

#[test]
fn a_cycle_opens_on_the_supervisors_word_and_closes_with_its_command() {
    check(
        "lockstep",
        ClockPace::Lockstep,
        0..100,
        &[
            // No order yet, then one that has not started the run: wait for the next order.
            step(seen(None, None), 0, WAIT_ORDERS),
            step(seen(order(false, u64::MAX, false), None), 1, WAIT_ORDERS),
            step(seen(go(), None), 2, publish(0)),
            // Open: sleep on the command, however long it takes.
            step(seen(go(), None), 3, wait_command(None)),
            step(seen(go(), Some(0)), 900, advance(0, true)),
            // The next cycle opens at once; the last cycle's command does not close it.
            step(seen(go(), Some(0)), 901, publish(1)),
            step(seen(go(), Some(0)), 902, wait_command(None)),
            step(seen(go(), Some(1)), 903, advance(1, true)),
        ],
    );
}

#[test]
fn a_held_run_waits_at_the_cycle_it_is_held_at() {
    let held_at = |k| order(true, k, false);
    check(
        "held",
        ClockPace::Lockstep,
        0..100,
        &[
            step(seen(held_at(1), None), 0, publish(0)),
            step(seen(held_at(1), Some(0)), 1, advance(0, true)),
            step(seen(held_at(1), Some(0)), 2, publish(1)),
            step(seen(held_at(1), Some(1)), 3, advance(1, true)),
            // Cycle 2 is past the hold: the clock waits for the supervisor to move it.
            step(seen(held_at(1), Some(1)), 4, WAIT_ORDERS),
            step(seen(held_at(3), Some(1)), 5, publish(2)),
        ],
    );
}

#[test]
fn an_abort_puts_the_stage_in_its_safe_state_and_ends_the_run() {
    let aborted = || order(true, u64::MAX, true);
    check(
        "before a cycle opens",
        ClockPace::Lockstep,
        0..100,
        &[
            step(seen(go(), None), 0, publish(0)),
            step(seen(go(), Some(0)), 1, advance(0, true)),
            step(seen(aborted(), Some(0)), 2, ClockStep::SafeState { k: 1 }),
            // Over: whatever comes, the clock waits for the stop.
            step(seen(go(), Some(1)), 3, WAIT_ORDERS),
        ],
    );
    check(
        "an abort that has not started the run",
        ClockPace::Lockstep,
        0..100,
        &[step(
            seen(order(false, 0, true), None),
            0,
            ClockStep::SafeState { k: 0 },
        )],
    );
    check(
        "while a cycle is open",
        ClockPace::Lockstep,
        0..100,
        &[
            step(seen(go(), None), 0, publish(0)),
            // The abort goes before the command that came with it.
            step(seen(aborted(), Some(0)), 1, ClockStep::SafeState { k: 0 }),
            step(seen(aborted(), Some(0)), 2, WAIT_ORDERS),
        ],
    );
}

#[test]
fn a_refused_or_dropped_command_closes_its_cycle_without_it() {
    let refused = ClockInputs {
        refused: Some(1),
        ..seen(go(), Some(0))
    };
    let dropped = ClockInputs {
        dropped: Some(1),
        ..seen(go(), Some(0))
    };
    let dropped_before = ClockInputs {
        dropped: Some(0),
        ..seen(go(), Some(0))
    };
    let opened_one = || {
        [
            step(seen(go(), None), 0, publish(0)),
            step(seen(go(), Some(0)), 1, advance(0, true)),
            step(seen(go(), Some(0)), 2, publish(1)),
        ]
    };
    let [a, b, c] = opened_one();
    check(
        "refused",
        ClockPace::Lockstep,
        0..100,
        &[a, b, c, step(refused, 3, advance(1, false))],
    );
    let [a, b, c] = opened_one();
    check(
        "dropped",
        ClockPace::Lockstep,
        0..100,
        &[a, b, c, step(dropped, 3, advance(1, false))],
    );
    // A drop of another cycle says nothing of this one.
    let [a, b, c] = opened_one();
    check(
        "dropped before",
        ClockPace::Lockstep,
        0..100,
        &[a, b, c, step(dropped_before, 3, wait_command(None))],
    );
}

#[test]
fn the_run_ends_when_a_cycle_says_so_or_at_its_last_cycle() {
    check(
        "mission complete",
        ClockPace::Lockstep,
        0..100,
        &[
            step(seen(go(), None), 0, publish(0)),
            Step {
                ends_run: true,
                ..step(seen(go(), Some(0)), 1, advance(0, true))
            },
            step(seen(go(), Some(0)), 2, WAIT_ORDERS),
        ],
    );
    check(
        "time limit",
        ClockPace::Lockstep,
        0..2,
        &[
            step(seen(go(), None), 0, publish(0)),
            step(seen(go(), Some(0)), 1, advance(0, true)),
            step(seen(go(), Some(0)), 2, publish(1)),
            step(seen(go(), Some(1)), 3, advance(1, true)),
            // No cycle 2, and no safe state for an abort after the end.
            step(seen(go(), Some(1)), 4, WAIT_ORDERS),
            step(seen(order(true, u64::MAX, true), Some(1)), 5, WAIT_ORDERS),
        ],
    );
    check(
        "resumed past its end",
        ClockPace::Lockstep,
        5..5,
        &[step(seen(go(), None), 0, WAIT_ORDERS)],
    );
}

#[test]
fn in_real_time_cycles_open_at_their_ticks_and_close_by_their_deadline() {
    let timed_out = |command| ClockInputs {
        timed_out: true,
        ..seen(go(), command)
    };
    check(
        "real time",
        REAL_TIME,
        // A restarted plant resumes at cycle 5: its ticks count from there.
        5..100,
        &[
            // The first cycle opens at once, its deadline 10 ms on.
            step(seen(go(), None), 100, publish_at(5, 100)),
            step(seen(go(), Some(4)), 101, wait_command(Some(110))),
            // Woken by something else: the same deadline.
            step(seen(go(), Some(4)), 105, wait_command(Some(110))),
            // Past it without the command: closed without it.
            step(timed_out(Some(4)), 110, advance(5, false)),
            // The next tick is a period after the first, not after the late cycle.
            step(seen(go(), Some(4)), 111, publish_at(6, 120)),
            // A command that came as the deadline passed is still taken.
            step(timed_out(Some(6)), 130, advance(6, true)),
            // A clock that is late sleeps until a tick already past: it publishes at once.
            step(seen(go(), Some(6)), 150, publish_at(7, 140)),
            step(seen(go(), Some(7)), 151, advance(7, true)),
        ],
    );
    check(
        "a deadline beats an abort",
        REAL_TIME,
        0..100,
        &[
            step(seen(go(), None), 0, publish_at(0, 0)),
            step(
                ClockInputs {
                    timed_out: true,
                    ..seen(order(true, u64::MAX, true), None)
                },
                10,
                advance(0, false),
            ),
            step(
                seen(order(true, u64::MAX, true), None),
                11,
                ClockStep::SafeState { k: 1 },
            ),
        ],
    );
}
