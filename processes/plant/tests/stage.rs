//! The plant process's computation cycle by cycle ([`PlantStage`], [`FinHold`]), without its
//! clock or topics: which fins a cycle applies, when the run ends, the safe state and where a
//! restarted plant resumes. One `check` helper per part, each driven by a table.

use auv_plant::{
    ClockMode, FinDemand, FinHold, InitialCondition, PlantConfig, PlantProcessConfig, PlantStage,
    PlantStageError, ResumePoint, WorldObstacle,
};
use ipc_types::{end_reason, mission_status, timing_flags, FinCommand};

const PERIOD_S: f64 = 0.05;

fn config(time_limit_s: f64) -> PlantProcessConfig {
    PlantProcessConfig {
        control_period_s: PERIOD_S,
        time_limit_s,
        initial: InitialCondition {
            position_m: [0.0, 0.0, 30.0],
            yaw_rad: 0.0,
            pitch_rad: 0.0,
            speed_mps: 3.0,
        },
        plant: PlantConfig::default(),
        obstacles: vec![WorldObstacle {
            id: 7,
            position_m: [100.0, 10.0, 30.0],
            velocity_mps: [-1.0, 0.5, 0.0],
            radius_m: 5.0,
        }],
        clock: ClockMode::Lockstep,
        fin_deadline_s: PERIOD_S,
        fin_hold_timeout_s: 0.1,
        resume: None,
    }
}

fn command(rudder_rad: f64, stern_rad: f64, status: u32) -> FinCommand {
    FinCommand {
        rudder_cmd_rad: rudder_rad,
        stern_cmd_rad: stern_rad,
        status,
        ..FinCommand::default()
    }
}

/// One cycle of a hold: the fin command `(rudder, stern)` that arrived (`None`: missed), the
/// demand `(rudder, stern)` expected and its timing flags.
type HoldCycle = (Option<(f64, f64)>, (f64, f64), u32);

/// Feeds the fin commands of consecutive cycles (`None`: missed) to a hold of `hold_timeout_s`
/// and compares each cycle's demand `(rudder, stern)` and flags.
fn check_hold(name: &str, hold_timeout_s: f64, cycles: &[HoldCycle]) {
    let mut hold = FinHold::new(hold_timeout_s, PERIOD_S);
    for (k, (fin, (rudder, stern), flags)) in (0..).zip(cycles) {
        let fin = fin.map(|(r, s)| command(r, s, mission_status::RUNNING));
        let (demand, got) = hold.demand(k, fin.as_ref());
        let want = FinDemand {
            rudder_rad: *rudder,
            stern_rad: *stern,
        };
        assert_eq!((demand, got), (want, *flags), "{name}: cycle {k}");
    }
}

#[test]
fn a_missed_command_holds_the_last_good_one_until_the_timeout_then_centres() {
    const MISSED: u32 = timing_flags::FIN_MISSED;
    const CENTRED: u32 = timing_flags::FIN_MISSED | timing_flags::FINS_CENTRED;
    // 0.1 s at 0.05 s a cycle: two missed cycles are held, the third is centred.
    check_hold(
        "held then centred",
        0.1,
        &[
            (Some((0.1, -0.2)), (0.1, -0.2), 0),
            (None, (0.1, -0.2), MISSED),
            (None, (0.1, -0.2), MISSED),
            (None, (0.0, 0.0), CENTRED),
            (Some((0.3, 0.0)), (0.3, 0.0), 0),
            (None, (0.3, 0.0), MISSED),
        ],
    );
    check_hold(
        "nothing good yet",
        0.1,
        &[
            (None, (0.0, 0.0), CENTRED),
            (Some((0.2, 0.1)), (0.2, 0.1), 0),
        ],
    );
    // A timeout between whole cycles rounds up: 0.06 s holds two cycles as well.
    check_hold(
        "rounded up",
        0.06,
        &[
            (Some((0.1, 0.1)), (0.1, 0.1), 0),
            (None, (0.1, 0.1), MISSED),
            (None, (0.1, 0.1), MISSED),
            (None, (0.0, 0.0), CENTRED),
        ],
    );
}

/// Runs a plant of `time_limit_s` through cycles with the given fin commands and compares each
/// cycle's end reason and whether the vehicle moved.
fn check_run(name: &str, time_limit_s: f64, cycles: &[(Option<u32>, u32, bool)]) {
    let mut stage = PlantStage::new(&config(time_limit_s)).expect("config");
    assert_eq!(stage.first_cycle(), 0, "{name}");
    for (k, (status, end, moves)) in (0..).zip(cycles) {
        let before = stage.nav(k);
        let before_truth = stage.truth(k);
        let fin = status.map(|s| command(0.05, 0.0, s));
        let advanced = stage.advance(k, fin.as_ref()).expect("step");
        assert_eq!(advanced.end_reason, *end, "{name}: cycle {k}");
        let after = stage.nav(k + 1);
        assert_eq!(after.header.cycle, k + 1, "{name}: cycle {k}");
        let moved = after.position_m != before.position_m;
        assert_eq!(moved, *moves, "{name}: cycle {k}: {before:?} -> {after:?}");
        let truth_moved =
            stage.truth(k + 1).obstacles[0].position_m != before_truth.obstacles[0].position_m;
        assert_eq!(truth_moved, *moves, "{name}: cycle {k}: the world");
    }
}

#[test]
fn the_run_ends_on_the_mission_s_word_or_at_the_time_limit_and_stands_still_then() {
    use end_reason::{MISSION_COMPLETE, NONE, TIME_LIMIT, WAYPOINT_MISSED};
    use mission_status::{COMPLETE, MISSED, RUNNING};
    assert_eq!(
        PlantStage::new(&config(0.2)).expect("config").end_cycle(),
        4
    );
    check_run(
        "complete",
        10.0,
        &[
            (Some(RUNNING), NONE, true),
            (Some(COMPLETE), MISSION_COMPLETE, false),
        ],
    );
    check_run("missed", 10.0, &[(Some(MISSED), WAYPOINT_MISSED, false)]);
    check_run(
        "time limit",
        0.2,
        &[
            (Some(RUNNING), NONE, true),
            (None, NONE, true),
            (Some(RUNNING), NONE, true),
            (Some(RUNNING), TIME_LIMIT, false),
        ],
    );
    // A missed command says nothing of the mission: the run goes on.
    check_run(
        "missed command",
        10.0,
        &[(None, NONE, true), (None, NONE, true)],
    );
}

#[test]
fn an_abort_applies_the_safe_state_and_ends_the_run_a_cycle_later() {
    let mut stage = PlantStage::new(&config(10.0)).expect("config");
    for k in 0..20 {
        stage
            .advance(k, Some(&command(0.1, 0.1, mission_status::RUNNING)))
            .expect("step");
    }
    let before = stage.nav(20);
    let end = stage.safe_state(20).expect("safe state");
    let (nav, timing) = (end.nav, end.timing);
    assert_eq!(end.actuators.header, nav.header);
    assert_eq!(nav.header.cycle, 21);
    assert_eq!(nav.header.sim_time_s, 20.0 * PERIOD_S + PERIOD_S);
    assert_eq!(timing.header, nav.header);
    assert_eq!(timing.end_reason, end_reason::ABORTED);
    assert_eq!(timing.flags, timing_flags::SAFE_STATE);
    // Rudder toward amidships, stern plane toward full rise (negative), both at the fins' rate.
    assert!(nav.rudder_rad < before.rudder_rad, "{before:?} -> {nav:?}");
    assert!(nav.stern_rad < before.stern_rad, "{before:?} -> {nav:?}");
    // The propeller's push goes off.
    assert!(
        nav.propeller_radps < before.propeller_radps,
        "{before:?} -> {nav:?}"
    );
}

#[test]
fn a_restarted_plant_resumes_where_the_run_stands() {
    let resume = ResumePoint {
        cycle: 100,
        position_m: [12.0, -3.0, 41.0],
        euler_rad: [0.01, -0.02, 0.7],
        velocity_body_mps: [2.9, 0.05, -0.01],
        rates_body_radps: [0.0, 0.001, 0.02],
        rudder_rad: 0.04,
        stern_rad: -0.03,
        propeller_radps: 250.0,
    };
    let stage = PlantStage::new(&PlantProcessConfig {
        resume: Some(resume.clone()),
        ..config(10.0)
    })
    .expect("config");
    assert_eq!(stage.first_cycle(), 100);
    let nav = stage.nav(100);
    assert_eq!(nav.header.sim_time_s, 5.0);
    assert_eq!(
        (nav.position_m, nav.velocity_body_mps, nav.rates_body_radps),
        (
            resume.position_m,
            resume.velocity_body_mps,
            resume.rates_body_radps
        )
    );
    // The attitude goes through the plant's quaternion: equal to the last bits.
    for (got, want) in nav.euler_rad.iter().zip(resume.euler_rad) {
        assert!((got - want).abs() < 1e-12, "{:?}", nav.euler_rad);
    }
    assert_eq!(
        (nav.rudder_rad, nav.stern_rad, nav.propeller_radps),
        (resume.rudder_rad, resume.stern_rad, resume.propeller_radps)
    );
    // The obstacle stands where its constant velocity has taken it after 5 s.
    assert_eq!(stage.truth(100).obstacles[0].position_m, [95.0, 12.5, 30.0]);
}

#[test]
fn a_bad_configuration_is_refused() {
    for (name, bad) in [
        (
            "period",
            PlantProcessConfig {
                control_period_s: f64::NAN,
                ..config(10.0)
            },
        ),
        (
            "time limit",
            PlantProcessConfig {
                time_limit_s: 0.0,
                ..config(10.0)
            },
        ),
        (
            "pitch",
            PlantProcessConfig {
                initial: InitialCondition {
                    pitch_rad: 2.0,
                    ..config(10.0).initial
                },
                ..config(10.0)
            },
        ),
    ] {
        assert!(
            matches!(PlantStage::new(&bad), Err(PlantStageError::Config(_))),
            "{name}"
        );
    }
}

#[test]
fn the_actuators_show_the_saturated_demand_and_the_speed_reference() {
    use ipc_types::actuator_flags::{RUDDER_SATURATED, STERN_SATURATED};
    let config = config(10.0);
    let limit = config.plant.fin_limit_deg.to_radians();
    let mut stage = PlantStage::new(&config).expect("config");
    let start = stage.actuators(0);
    assert_eq!(
        (start.rudder_demand_rad, start.stern_demand_rad, start.flags),
        (0.0, 0.0, 0)
    );
    assert_eq!(start.speed_reference_mps, config.plant.surge_speed_mps);
    // (rudder, stern) commanded -> (rudder, stern) demanded, flags.
    let cases = [
        ((0.1, -0.05), (0.1, -0.05), 0),
        ((2.0 * limit, 0.0), (limit, 0.0), RUDDER_SATURATED),
        ((-0.2, -limit), (-0.2, -limit), STERN_SATURATED),
    ];
    for (k, ((rudder, stern), (want_rudder, want_stern), flags)) in (0..).zip(cases) {
        stage
            .advance(k, Some(&command(rudder, stern, mission_status::RUNNING)))
            .expect("step");
        let a = stage.actuators(k + 1);
        let nav = stage.nav(k + 1);
        assert_eq!(
            (a.rudder_demand_rad, a.stern_demand_rad, a.flags),
            (want_rudder, want_stern, flags),
            "cycle {k}"
        );
        assert_eq!(
            (a.rudder_rad, a.stern_rad, a.propeller_radps),
            (nav.rudder_rad, nav.stern_rad, nav.propeller_radps)
        );
        assert_eq!(a.header, nav.header);
    }
    stage.safe_state(3).expect("safe state");
    let a = stage.actuators(4);
    assert_eq!(a.speed_reference_mps, 0.0);
    assert_eq!((a.rudder_demand_rad, a.stern_demand_rad), (0.0, -limit));
    assert_eq!(a.flags, STERN_SATURATED);
}
