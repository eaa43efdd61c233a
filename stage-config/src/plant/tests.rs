//! The plant process's configuration refuses what the plant's world would: every obstacle check
//! of [`validate_obstacles`] through [`PlantProcessConfig::validate`], the first fault named.
//! The table of cases is run by one `check` helper.

use super::*;

fn obstacle(id: u32, position_m: [f64; 3], velocity_mps: [f64; 3], radius_m: f64) -> WorldObstacle {
    WorldObstacle {
        id,
        position_m,
        velocity_mps,
        radius_m,
    }
}

/// A valid process configuration with `obstacles`.
fn config(obstacles: Vec<WorldObstacle>) -> PlantProcessConfig {
    PlantProcessConfig {
        control_period_s: 0.1,
        time_limit_s: 60.0,
        initial: InitialCondition {
            position_m: [0.0, 0.0, 30.0],
            yaw_rad: 0.0,
            pitch_rad: 0.0,
            speed_mps: 3.0,
        },
        plant: PlantConfig::default(),
        obstacles,
        clock: ClockMode::Lockstep,
        fin_deadline_s: 0.05,
        fin_hold_timeout_s: 0.5,
        resume: None,
    }
}

/// Each set of obstacles is refused by [`validate_obstacles`] with the error given (accepted
/// when `None`), and the process configuration holding it with the same error.
fn check(cases: &[(&str, Vec<WorldObstacle>, Option<WorldError>)]) {
    let mut failures = Vec::new();
    for (name, obstacles, expect) in cases {
        let got = validate_obstacles(obstacles).err();
        if got != *expect {
            failures.push(format!("{name}: expected {expect:?}, got {got:?}"));
        }
        let whole = config(obstacles.clone()).validate().err();
        let want = expect.clone().map(ProcessConfigError::World);
        if whole != want {
            failures.push(format!("{name}: the process config gave {whole:?}"));
        }
    }
    assert!(
        failures.is_empty(),
        "failed cases:\n{}",
        failures.join("\n")
    );
}

#[test]
fn obstacles_are_checked_as_the_world_checks_them() {
    use WorldError::{DuplicateId, NotFinite, RadiusNotPositive};
    let ok = |id| obstacle(id, [300.0, -300.0, 300.0], [-2.5, 1.0, -2.0], 60.0);
    check(&[
        ("no obstacles", vec![], None),
        ("two obstacles", vec![ok(1), ok(2)], None),
        (
            "NaN position",
            vec![obstacle(4, [0.0, f64::NAN, 0.0], [0.0; 3], 1.0)],
            Some(NotFinite {
                id: 4,
                field: "position_m",
            }),
        ),
        (
            "infinite velocity",
            vec![obstacle(4, [0.0; 3], [0.0, 0.0, f64::INFINITY], 1.0)],
            Some(NotFinite {
                id: 4,
                field: "velocity_mps",
            }),
        ),
        (
            "NaN radius",
            vec![obstacle(4, [0.0; 3], [0.0; 3], f64::NAN)],
            Some(NotFinite {
                id: 4,
                field: "radius_m",
            }),
        ),
        (
            "zero radius",
            vec![obstacle(4, [0.0; 3], [0.0; 3], 0.0)],
            Some(RadiusNotPositive {
                id: 4,
                radius_m: 0.0,
            }),
        ),
        (
            "negative radius",
            vec![ok(1), obstacle(5, [0.0; 3], [0.0; 3], -1.0)],
            Some(RadiusNotPositive {
                id: 5,
                radius_m: -1.0,
            }),
        ),
        (
            "duplicate id",
            vec![ok(3), ok(1), ok(3)],
            Some(DuplicateId { id: 3 }),
        ),
        (
            "the first fault in order: the position before the radius",
            vec![obstacle(6, [f64::NAN; 3], [0.0; 3], 0.0)],
            Some(NotFinite {
                id: 6,
                field: "position_m",
            }),
        ),
        (
            "the first fault in order: an earlier obstacle first",
            vec![
                obstacle(7, [0.0; 3], [0.0; 3], 0.0),
                obstacle(8, [f64::NAN; 3], [0.0; 3], 1.0),
            ],
            Some(RadiusNotPositive {
                id: 7,
                radius_m: 0.0,
            }),
        ),
    ]);
}

#[test]
fn the_obstacle_messages_name_the_obstacle() {
    for (error, text) in [
        (
            WorldError::NotFinite {
                id: 2,
                field: "velocity_mps",
            },
            "obstacle 2: `velocity_mps` is not finite",
        ),
        (
            WorldError::RadiusNotPositive {
                id: 2,
                radius_m: 0.0,
            },
            "obstacle 2: radius 0 m must be positive",
        ),
        (
            WorldError::DuplicateId { id: 3 },
            "obstacle id 3 appears more than once",
        ),
    ] {
        assert_eq!(error.to_string(), text);
        assert_eq!(ProcessConfigError::World(error).to_string(), text);
    }
}
