//! The supervisor's decisions, cycle by cycle, without a run: one `check` helper per decision,
//! each fed a table.

use super::*;
use ProcessKind::{Autopilot, Logger, Planner, Plant, Sonar};

const PERIOD: Duration = Duration::from_millis(20);

/// Cycles answered per process, as a table writes them.
type Cycles = &'static [(ProcessKind, u64)];

fn answered(cycles: &[(ProcessKind, u64)]) -> BTreeMap<ProcessKind, u64> {
    cycles.iter().copied().collect()
}

fn response(action: Action, max_restarts: u32, after: Option<Action>) -> Response {
    Response {
        action,
        max_restarts,
        backoff_s: 0.25,
        after_restarts: after,
    }
}

fn check_exit(cases: &[(Response, ProcessKind, u32, ExitResponse)]) {
    for (response, process, used, expected) in cases {
        assert_eq!(
            on_exit(response, *process, *used),
            *expected,
            "{response:?} {process:?} after {used} restarts"
        );
    }
}

#[test]
fn a_death_is_restarted_until_the_restarts_are_used_up_then_degraded_or_aborted() {
    use ExitResponse::*;
    let restart = response(Action::Restart, 2, None);
    let backoff = Duration::from_millis(250);
    check_exit(&[
        (restart, Planner, 0, Restart { backoff }),
        (restart, Planner, 1, Restart { backoff }),
        // Used up: a stage aborts by default, the logger is done without.
        (restart, Planner, 2, AbortRestartsUsedUp { max_restarts: 2 }),
        (restart, Logger, 2, GoOnWithout { max_restarts: 2 }),
        (restart, Plant, 5, AbortRestartsUsedUp { max_restarts: 2 }),
        // As the launch file says after the restarts.
        (
            response(Action::Restart, 1, Some(Action::Degrade)),
            Sonar,
            1,
            GoOnWithout { max_restarts: 1 },
        ),
        (
            response(Action::Restart, 1, Some(Action::Abort)),
            Logger,
            1,
            AbortRestartsUsedUp { max_restarts: 1 },
        ),
        (
            response(Action::Restart, 0, None),
            Autopilot,
            0,
            AbortRestartsUsedUp { max_restarts: 0 },
        ),
        // Degrade: stages are done without, the plant cannot be.
        (response(Action::Degrade, 3, None), Sonar, 0, Degrade),
        (response(Action::Degrade, 3, None), Plant, 0, Abort),
        (response(Action::Abort, 3, None), Autopilot, 0, Abort),
    ]);
}

/// One hang check: the run's clock, what each process answered, when the navigation states
/// of cycles arrived (ms after the start), the time of the check (ms), the expected suspect.
struct HangCase {
    name: &'static str,
    lockstep: bool,
    running: &'static [ProcessKind],
    answered: &'static [(ProcessKind, u64)],
    nav_arrived_ms: &'static [(u64, u64)],
    expect_from_ms: u64,
    hung: &'static [ProcessKind],
    now_ms: u64,
    suspect: Option<ProcessKind>,
}

fn check_hangs(limit: Duration, cases: &[HangCase]) {
    let start = Instant::now();
    let at = |ms: u64| start + Duration::from_millis(ms);
    for case in cases {
        let nav_arrival = case
            .nav_arrived_ms
            .iter()
            .map(|(cycle, ms)| (*cycle, at(*ms)))
            .collect();
        let hung: Vec<(ProcessKind, Instant)> = case.hung.iter().map(|p| (*p, start)).collect();
        let suspect = hang_suspect(&HangView {
            lockstep: case.lockstep,
            now: at(case.now_ms),
            limit,
            expect_from: at(case.expect_from_ms),
            running: case.running,
            answered: &answered(case.answered),
            nav_arrival: &nav_arrival,
            hung: &hung,
        });
        assert_eq!(suspect, case.suspect, "{}", case.name);
    }
}

const ALL: &[ProcessKind] = &[Logger, Plant, Sonar, Planner, Autopilot];
/// Every process has answered cycle 9; cycle 10 is in flight.
const AT_NINE: &[(ProcessKind, u64)] = &[
    (Logger, 10),
    (Plant, 10),
    (Sonar, 10),
    (Planner, 10),
    (Autopilot, 10),
];
/// The sonar answered cycle 10, the planner not.
const PLANNER_BEHIND: &[(ProcessKind, u64)] = &[
    (Logger, 11),
    (Plant, 10),
    (Sonar, 11),
    (Planner, 10),
    (Autopilot, 10),
];

/// Real time: the planner has not answered cycle 10, everyone else has gone on.
const PLANNER_STUCK: &[(ProcessKind, u64)] = &[
    (Logger, 11),
    (Plant, 11),
    (Sonar, 11),
    (Planner, 10),
    (Autopilot, 11),
];

#[test]
fn the_first_stage_the_run_waits_for_is_hung_once_the_limit_has_passed() {
    let limit = Duration::from_millis(200);
    let case = |name, lockstep, answered, now_ms, suspect| HangCase {
        name,
        lockstep,
        running: ALL,
        answered,
        nav_arrived_ms: &[(10, 1_000)],
        expect_from_ms: 0,
        hung: &[],
        now_ms,
        suspect,
    };
    check_hangs(
        limit,
        &[
            case("within the limit", true, PLANNER_BEHIND, 1_150, None),
            case(
                "past it, lockstep",
                true,
                PLANNER_BEHIND,
                1_250,
                Some(Planner),
            ),
            // In real time the plant goes on with the held fin command and the autopilot with
            // held guidance: the planner alone is behind.
            case(
                "past it, real time",
                false,
                PLANNER_STUCK,
                1_250,
                Some(Planner),
            ),
            // The sonar has answered cycle 10 and waits for nothing: no suspect.
            case("everyone at nine, early", true, AT_NINE, 1_100, None),
            // Everyone at nine and cycle 10 overdue: the first stage of the pipeline.
            case("everyone at nine, late", true, AT_NINE, 1_300, Some(Sonar)),
            HangCase {
                name: "no navigation state of the next cycle yet",
                nav_arrived_ms: &[],
                ..case("", true, PLANNER_BEHIND, 5_000, None)
            },
            HangCase {
                name: "held for a restart until 1.2 s",
                expect_from_ms: 1_200,
                ..case("", true, PLANNER_BEHIND, 1_300, None)
            },
            HangCase {
                name: "already reported",
                hung: &[Planner],
                ..case("", true, PLANNER_BEHIND, 1_300, None)
            },
            HangCase {
                name: "not running (its restarts used up)",
                running: &[Logger, Plant, Sonar, Autopilot],
                ..case("", false, PLANNER_STUCK, 1_300, None)
            },
        ],
    );
}

#[test]
fn the_logger_gets_at_least_its_own_minimum_and_is_suspect_behind_the_stages_in_lockstep() {
    let limit = Duration::from_millis(200);
    // Every stage has answered cycle 10; the logger is still at 9.
    let logger_behind: &[(ProcessKind, u64)] = &[
        (Logger, 10),
        (Plant, 11),
        (Sonar, 11),
        (Planner, 11),
        (Autopilot, 11),
    ];
    let case = |name, lockstep, now_ms, suspect| HangCase {
        name,
        lockstep,
        running: ALL,
        answered: logger_behind,
        nav_arrived_ms: &[(10, 1_000)],
        expect_from_ms: 0,
        hung: &[],
        now_ms,
        suspect,
    };
    let min_ms = LOGGER_HANG_MIN.as_millis() as u64;
    check_hangs(
        limit,
        &[
            case("past the stage limit", true, 1_500, None),
            case("past its own", true, 1_001 + min_ms, Some(Logger)),
            case(
                "real time, past its own",
                false,
                1_001 + min_ms,
                Some(Logger),
            ),
        ],
    );
}

#[test]
fn a_fault_comes_at_its_cycle_once_the_run_is_held_before_it() {
    let fault = |process, cycle| PlannedFault {
        cycle,
        process,
        kind: FaultKind::Kill,
        duration: Duration::ZERO,
    };
    let elapsed = |cycles: u32| PERIOD * cycles;
    // (fault, lockstep, answered, elapsed, due)
    let cases: &[(PlannedFault, bool, Cycles, Duration, bool)] = &[
        (fault(Planner, 0), true, &[], Duration::ZERO, true),
        // Held at cycle 9: due once every stage has answered it.
        (fault(Planner, 10), true, AT_NINE, Duration::ZERO, true),
        (fault(Planner, 11), true, AT_NINE, Duration::ZERO, false),
        (
            fault(Planner, 11),
            true,
            PLANNER_BEHIND,
            Duration::ZERO,
            false,
        ),
        // The logger must also have written the cycle before.
        (
            fault(Logger, 11),
            true,
            &[
                (Logger, 10),
                (Plant, 11),
                (Sonar, 11),
                (Planner, 11),
                (Autopilot, 11),
            ],
            Duration::ZERO,
            false,
        ),
        (
            fault(Logger, 11),
            true,
            &[
                (Logger, 11),
                (Plant, 11),
                (Sonar, 11),
                (Planner, 11),
                (Autopilot, 11),
            ],
            Duration::ZERO,
            true,
        ),
        // Real time: by the wall clock alone.
        (fault(Planner, 50), false, &[], elapsed(49), false),
        (fault(Planner, 50), false, &[], elapsed(50), true),
    ];
    for (fault, lockstep, cycles, elapsed, due) in cases {
        assert_eq!(
            fault_due(fault, *lockstep, &answered(cycles), *elapsed, PERIOD),
            *due,
            "{fault:?} lockstep {lockstep} {cycles:?} {elapsed:?}"
        );
    }
    assert!(all_answered(&answered(AT_NINE), 9));
    assert!(!all_answered(&answered(PLANNER_BEHIND), 10));
}

#[test]
fn the_run_is_over_when_every_stage_answered_the_last_cycle_or_real_time_waited_enough() {
    let done: &[(ProcessKind, u64)] = &[(Sonar, 101), (Planner, 101), (Autopilot, 101)];
    let autopilot_behind: &[(ProcessKind, u64)] = &[(Sonar, 101), (Planner, 101), (Autopilot, 100)];
    let enough = PERIOD * (CYCLES_BEFORE_CLOSING as u32 + 1);
    // (reason, answered, next cycle to the metrics, lockstep, since the end, over)
    let cases: &[(u32, Cycles, u64, bool, Duration, bool)] = &[
        (
            end_reason::MISSION_COMPLETE,
            done,
            101,
            true,
            Duration::ZERO,
            true,
        ),
        // The metrics have not had the last cycle yet.
        (
            end_reason::MISSION_COMPLETE,
            done,
            100,
            true,
            Duration::ZERO,
            false,
        ),
        (
            end_reason::TIME_LIMIT,
            autopilot_behind,
            101,
            true,
            enough,
            false,
        ),
        (
            end_reason::TIME_LIMIT,
            autopilot_behind,
            101,
            false,
            enough,
            true,
        ),
        (
            end_reason::TIME_LIMIT,
            autopilot_behind,
            101,
            false,
            PERIOD,
            false,
        ),
        // An abort ends the run at once.
        (end_reason::ABORTED, &[], 0, true, Duration::ZERO, true),
    ];
    for (reason, cycles, next, lockstep, since, over) in cases {
        assert_eq!(
            finished(
                (100, *reason),
                &answered(cycles),
                *next,
                *lockstep,
                *since,
                PERIOD
            ),
            *over,
            "reason {reason} {cycles:?} next {next} lockstep {lockstep} {since:?}"
        );
    }
    for (reason, end) in [
        (end_reason::ABORTED, RunEnd::Aborted),
        (end_reason::MISSION_COMPLETE, RunEnd::MissionComplete),
        (end_reason::WAYPOINT_MISSED, RunEnd::WaypointMissed),
        (end_reason::TIME_LIMIT, RunEnd::TimeLimit),
    ] {
        assert_eq!(run_end(reason), end);
    }
}

#[test]
fn the_hang_limit_is_the_lockstep_limit_or_periods_with_a_floor() {
    let deadlines = DeadlineSettings {
        hang_periods: 10,
        min_hang_s: 0.25,
        lockstep_hang_s: 5.0,
        ..DeadlineSettings::default()
    };
    assert_eq!(hang_limit(&deadlines, true, PERIOD), Duration::from_secs(5));
    // 10 periods of 20 ms are 200 ms, below the 250 ms floor.
    assert_eq!(
        hang_limit(&deadlines, false, PERIOD),
        Duration::from_millis(250)
    );
    assert_eq!(
        hang_limit(&deadlines, false, Duration::from_millis(100)),
        Duration::from_secs(1)
    );
}
