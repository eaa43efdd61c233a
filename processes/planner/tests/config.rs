//! Configuration: validation of every value, and reading from TOML (unknown keys refused).

use auv_planner::{Algorithm, Planner, PlannerConfig, PlannerConfigError, VffConfig};

type Mutate = fn(&mut PlannerConfig);
type Expect = fn(&Result<(), PlannerConfigError>) -> bool;

struct ValidationCase {
    name: &'static str,
    mutate: Mutate,
    expect: Expect,
}

fn invalid_field(r: &Result<(), PlannerConfigError>, field: &str) -> bool {
    matches!(r, Err(PlannerConfigError::InvalidValue { field: f, .. }) if *f == field)
}

fn vff_mut(config: &mut PlannerConfig) -> &mut VffConfig {
    match &mut config.algorithm {
        Algorithm::Vff(vff) => vff,
        Algorithm::Mvff(_) => panic!("the default configuration is VFF"),
    }
}

fn check_validation(case: &ValidationCase) {
    let mut config = PlannerConfig::default();
    (case.mutate)(&mut config);
    let result = config.validate();
    assert!(
        (case.expect)(&result),
        "{}: unexpected result {result:?}",
        case.name
    );
    // Planner::new agrees with validate().
    let planner = Planner::new(config);
    assert_eq!(
        planner.is_ok(),
        result.is_ok(),
        "{}: Planner::new disagrees",
        case.name
    );
    if let Err(e) = result {
        assert!(!e.to_string().is_empty(), "{}: empty message", case.name);
    }
}

#[test]
fn config_validation() {
    let cases = [
        ValidationCase {
            name: "default is valid",
            mutate: |_| {},
            expect: |r| r.is_ok(),
        },
        ValidationCase {
            name: "one waypoint",
            mutate: |c| c.waypoints_m.truncate(1),
            expect: |r| matches!(r, Err(PlannerConfigError::TooFewWaypoints { count: 1 })),
        },
        ValidationCase {
            name: "no waypoints",
            mutate: |c| c.waypoints_m.clear(),
            expect: |r| matches!(r, Err(PlannerConfigError::TooFewWaypoints { count: 0 })),
        },
        ValidationCase {
            name: "NaN waypoint",
            mutate: |c| c.waypoints_m[1][2] = f64::NAN,
            expect: |r| {
                matches!(
                    r,
                    Err(PlannerConfigError::NonFiniteWaypoint { index: 1, .. })
                )
            },
        },
        ValidationCase {
            name: "infinite waypoint",
            mutate: |c| c.waypoints_m[0][0] = f64::NEG_INFINITY,
            expect: |r| {
                matches!(
                    r,
                    Err(PlannerConfigError::NonFiniteWaypoint { index: 0, .. })
                )
            },
        },
        ValidationCase {
            name: "duplicate consecutive waypoints",
            mutate: |c| c.waypoints_m = vec![[0.0; 3], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
            expect: |r| matches!(r, Err(PlannerConfigError::DuplicateWaypoint { index: 1 })),
        },
        ValidationCase {
            name: "returning to an earlier waypoint is fine",
            mutate: |c| c.waypoints_m = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0; 3]],
            expect: |r| r.is_ok(),
        },
        ValidationCase {
            name: "zero acceptance radius",
            mutate: |c| c.acceptance_radius_m = 0.0,
            expect: |r| invalid_field(r, "acceptance_radius_m"),
        },
        ValidationCase {
            name: "NaN acceptance radius",
            mutate: |c| c.acceptance_radius_m = f64::NAN,
            expect: |r| invalid_field(r, "acceptance_radius_m"),
        },
        ValidationCase {
            name: "negative vehicle radius",
            mutate: |c| c.vehicle_radius_m = -1.0,
            expect: |r| invalid_field(r, "vehicle_radius_m"),
        },
        ValidationCase {
            name: "point vehicle is fine",
            mutate: |c| c.vehicle_radius_m = 0.0,
            expect: |r| r.is_ok(),
        },
        ValidationCase {
            name: "negative avoidance radius",
            mutate: |c| c.avoidance_radius_m = -150.0,
            expect: |r| invalid_field(r, "avoidance_radius_m"),
        },
        ValidationCase {
            name: "infinite avoidance radius",
            mutate: |c| c.avoidance_radius_m = f64::INFINITY,
            expect: |r| invalid_field(r, "avoidance_radius_m"),
        },
        ValidationCase {
            name: "avoidance onset inside the vehicle circle",
            mutate: |c| c.avoidance_radius_m = c.vehicle_radius_m,
            expect: |r| matches!(r, Err(PlannerConfigError::AvoidanceInsideVehicle { .. })),
        },
        ValidationCase {
            name: "zero pitch limit",
            mutate: |c| c.max_pitch_cmd_deg = 0.0,
            expect: |r| invalid_field(r, "max_pitch_cmd_deg"),
        },
        ValidationCase {
            name: "pitch limit 90 deg is fine",
            mutate: |c| c.max_pitch_cmd_deg = 90.0,
            expect: |r| r.is_ok(),
        },
        ValidationCase {
            name: "pitch limit beyond 90 deg",
            mutate: |c| c.max_pitch_cmd_deg = 91.0,
            expect: |r| invalid_field(r, "max_pitch_cmd_deg"),
        },
        ValidationCase {
            name: "NaN pitch limit",
            mutate: |c| c.max_pitch_cmd_deg = f64::NAN,
            expect: |r| invalid_field(r, "max_pitch_cmd_deg"),
        },
        ValidationCase {
            name: "zero attraction",
            mutate: |c| vff_mut(c).attract_magnitude = 0.0,
            expect: |r| invalid_field(r, "algorithm.attract_magnitude"),
        },
        ValidationCase {
            name: "negative track magnitude",
            mutate: |c| vff_mut(c).track_magnitude = -0.1,
            expect: |r| invalid_field(r, "algorithm.track_magnitude"),
        },
        ValidationCase {
            name: "zero track magnitude (pure VFF) is fine",
            mutate: |c| vff_mut(c).track_magnitude = 0.0,
            expect: |r| r.is_ok(),
        },
        ValidationCase {
            name: "NaN repulsion",
            mutate: |c| vff_mut(c).repulse_magnitude = f64::NAN,
            expect: |r| invalid_field(r, "algorithm.repulse_magnitude"),
        },
    ];
    for case in &cases {
        check_validation(case);
    }
}

const VALID_TOML: &str = r#"
waypoints_m = [[100.0, -100.0, 100.0], [500.0, -500.0, 500.0]]
acceptance_radius_m = 10
vehicle_radius_m = 20.0
avoidance_radius_m = 150.0
max_pitch_cmd_deg = 45.0

[algorithm]
kind = "vff"
attract_magnitude = 1.0
track_magnitude = 0.3
repulse_magnitude = 2
"#;

struct TomlCase {
    name: &'static str,
    text: String,
    /// The parsed config, or None when parsing must fail.
    want: Option<PlannerConfig>,
}

fn check_toml(case: &TomlCase) {
    let parsed: Result<PlannerConfig, toml::de::Error> = toml::from_str(&case.text);
    match (&parsed, &case.want) {
        (Ok(got), Some(want)) => assert_eq!(got, want, "{}", case.name),
        (Err(_), None) => {}
        (Ok(got), None) => panic!("{}: accepted {got:?}", case.name),
        (Err(e), Some(_)) => panic!("{}: refused: {e}", case.name),
    }
}

#[test]
fn config_from_toml() {
    let default_text = toml::to_string(&PlannerConfig::default())
        .unwrap_or_else(|e| panic!("default does not serialize: {e}"));
    let cases = [
        TomlCase {
            name: "the default, written out (integers accepted for floats)",
            text: VALID_TOML.to_string(),
            want: Some(PlannerConfig::default()),
        },
        TomlCase {
            name: "round trip of the default",
            text: default_text,
            want: Some(PlannerConfig::default()),
        },
        TomlCase {
            name: "unknown top-level key",
            text: VALID_TOML.replace(
                "max_pitch_cmd_deg = 45.0",
                "max_pitch_cmd_deg = 45.0\nmax_roll_cmd_deg = 10.0",
            ),
            want: None,
        },
        TomlCase {
            name: "unknown algorithm key",
            text: format!("{VALID_TOML}gain = 1.0\n"),
            want: None,
        },
        TomlCase {
            name: "unknown algorithm kind",
            text: VALID_TOML.replace("kind = \"vff\"", "kind = \"potential_field\""),
            want: None,
        },
        TomlCase {
            name: "missing algorithm kind",
            text: VALID_TOML.replace("kind = \"vff\"", ""),
            want: None,
        },
        TomlCase {
            name: "missing key",
            text: VALID_TOML.replace("vehicle_radius_m = 20.0", ""),
            want: None,
        },
        TomlCase {
            name: "a waypoint with two coordinates",
            text: VALID_TOML.replace("[500.0, -500.0, 500.0]", "[500.0, -500.0]"),
            want: None,
        },
    ];
    for case in &cases {
        check_toml(case);
    }
}
