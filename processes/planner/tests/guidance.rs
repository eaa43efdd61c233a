//! The planner's cycle: obstacles push the command away, the onset radius, leg switching and
//! completion, non-finite inputs, the obstacle capacity.

mod common;

use std::f64::consts::PI;

use auv_planner::{
    Algorithm, Guidance, MissionStatus, ObstacleInput, Planner, PlannerConfig, VehicleInput,
    VffConfig, MAX_OBSTACLES,
};
use common::*;

/// A level leg due north at 100 m depth.
const LEVEL_NORTH: [[f64; 3]; 2] = [[0.0, 0.0, 100.0], [1000.0, 0.0, 100.0]];

/// On the level leg, heading north at 3 m/s, level.
fn cruising() -> VehicleInput {
    vehicle([100.0, 0.0, 100.0], [3.0, 0.0, 0.0], 0.0, 0.0)
}

fn planner(config: PlannerConfig) -> Planner {
    Planner::new(config).unwrap_or_else(|e| panic!("config refused: {e}"))
}

fn vff(config: &PlannerConfig) -> VffConfig {
    match config.algorithm {
        Algorithm::Vff(vff) => vff,
        Algorithm::Mvff(_) => panic!("the default configuration is VFF"),
    }
}

#[derive(Debug, Clone, Copy)]
enum Turn {
    /// Negative (port for heading, down for pitch).
    Negative,
    /// Positive (starboard for heading, up for pitch).
    Positive,
    /// Unchanged.
    Zero,
    /// Turned round (heading only).
    Reverse,
}

struct PushCase {
    name: &'static str,
    obstacle: [f64; 3],
    heading: Turn,
    pitch: Turn,
}

fn check_turn(name: &str, what: &str, value: f64, turn: Turn) {
    const SMALL: f64 = 1e-9;
    let ok = match turn {
        Turn::Negative => value < -SMALL,
        Turn::Positive => value > SMALL,
        Turn::Zero => value.abs() <= SMALL,
        Turn::Reverse => (value.abs() - PI).abs() <= SMALL,
    };
    assert!(ok, "{name}: {what} = {value} rad, want {turn:?}");
}

fn check_push(case: &PushCase) {
    let name = case.name;
    let config = config_with(&LEVEL_NORTH);
    let vff = vff(&config);
    let mut p = planner(config);
    let veh = cruising();
    let obs = obstacle(3, case.obstacle, [0.0, 0.0, 0.0], 60.0);
    let g = p.step(&veh, &[obs]);
    assert_eq!(g.status, MissionStatus::Running, "{name}");
    assert_eq!(g.obstacle_count, 1, "{name}: considered");
    let term = g.active_obstacles()[0];
    assert_eq!(term.geometry.id, 3, "{name}: id");
    assert_close(
        name,
        "gamma",
        term.gamma.horizontal,
        vff.repulse_magnitude,
        0.0,
    );
    assert_close(
        name,
        "gamma",
        term.gamma.vertical,
        vff.repulse_magnitude,
        0.0,
    );
    assert_vec(name, "F_r", &g.forces.repulse, &term.force, 1e-12);
    // The resultant (hence the command) points away from the obstacle.
    let toward = obs.position_m - veh.position_m;
    assert!(
        g.forces.resultant.dot(&toward) < 0.0 || toward.norm() == 0.0,
        "{name}: R {:?} does not point away from the obstacle",
        g.forces.resultant
    );
    // Without the obstacle the command is straight on: heading 0, pitch 0.
    check_turn(name, "heading", g.heading_cmd_rad, case.heading);
    check_turn(name, "pitch", g.pitch_cmd_rad, case.pitch);
}

#[test]
fn an_obstacle_ahead_pushes_the_command_away() {
    let cases = [
        PushCase {
            name: "ahead, slightly to starboard: turn to port",
            obstacle: [200.0, 5.0, 100.0],
            heading: Turn::Negative,
            pitch: Turn::Zero,
        },
        PushCase {
            name: "ahead, slightly to port: turn to starboard",
            obstacle: [200.0, -5.0, 100.0],
            heading: Turn::Positive,
            pitch: Turn::Zero,
        },
        PushCase {
            name: "ahead, slightly above: turn round, diving",
            obstacle: [200.0, 0.0, 95.0],
            heading: Turn::Reverse,
            pitch: Turn::Negative,
        },
        PushCase {
            name: "ahead, slightly below: turn round, climbing",
            obstacle: [200.0, 0.0, 105.0],
            heading: Turn::Reverse,
            pitch: Turn::Positive,
        },
        PushCase {
            name: "starboard beam: turn to port",
            obstacle: [100.0, 100.0, 100.0],
            heading: Turn::Negative,
            pitch: Turn::Zero,
        },
        PushCase {
            name: "dead ahead: repulsion beats attraction, turn round",
            obstacle: [200.0, 0.0, 100.0],
            heading: Turn::Reverse,
            pitch: Turn::Zero,
        },
        PushCase {
            name: "centred on the vehicle: escape to starboard of the track",
            obstacle: [100.0, 0.0, 100.0],
            heading: Turn::Positive,
            pitch: Turn::Zero,
        },
    ];
    for case in &cases {
        check_push(case);
    }
}

struct OnsetCase {
    name: &'static str,
    distance_m: f64,
    considered: bool,
}

fn check_onset(case: &OnsetCase) {
    let name = case.name;
    let config = config_with(&LEVEL_NORTH);
    let onset = config.avoidance_radius_m;
    let mut with = planner(config.clone());
    let mut without = planner(config);
    let veh = cruising();
    // Ahead and to starboard, along a diagonal, at the given centre distance.
    let direction = v3(1.0, 1.0, 0.0).normalize();
    let centre = veh.position_m + direction * case.distance_m;
    let obs = obstacle(1, centre.into(), [0.0, 0.0, 0.0], 60.0);
    let g = with.step(&veh, &[obs]);
    let free = without.step(&veh, &[]);
    assert_eq!(
        g.obstacle_count,
        usize::from(case.considered),
        "{name}: considered (onset {onset} m)"
    );
    if case.considered {
        assert!(g.forces.repulse.norm() > 0.0, "{name}: no repulsion");
    } else {
        assert_eq!(g.forces, free.forces, "{name}: forces");
        assert_eq!(g.heading_cmd_rad, free.heading_cmd_rad, "{name}: heading");
        assert_eq!(g.pitch_cmd_rad, free.pitch_cmd_rad, "{name}: pitch");
    }
}

#[test]
fn obstacles_outside_the_onset_are_ignored() {
    let onset = PlannerConfig::default().avoidance_radius_m;
    let cases = [
        OnsetCase {
            name: "just inside",
            distance_m: onset - 0.1,
            considered: true,
        },
        OnsetCase {
            name: "well inside",
            distance_m: onset / 2.0,
            considered: true,
        },
        OnsetCase {
            name: "on the boundary (strict)",
            distance_m: onset,
            considered: false,
        },
        OnsetCase {
            name: "just outside",
            distance_m: onset + 0.1,
            considered: false,
        },
        OnsetCase {
            name: "far away",
            distance_m: 10.0 * onset,
            considered: false,
        },
    ];
    for case in &cases {
        check_onset(case);
    }
}

/// Three legs: north 100 m, east 100 m, down 50 m.
const THREE_LEGS: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [100.0, 0.0, 0.0],
    [100.0, 100.0, 0.0],
    [100.0, 100.0, 50.0],
];

struct SwitchCase {
    name: &'static str,
    /// Vehicle positions fed in order, with the leg index and status expected after each.
    steps: &'static [([f64; 3], usize, MissionStatus)],
}

fn check_switching(case: &SwitchCase) {
    use MissionStatus::Running;
    let name = case.name;
    let mut p = planner(config_with(&THREE_LEGS));
    let mut last_running: Option<Guidance> = None;
    for (i, &(position, leg, status)) in case.steps.iter().enumerate() {
        let g = p.step(&vehicle(position, [0.0, 0.0, 0.0], 0.0, 0.0), &[]);
        assert_eq!(g.leg_index, leg, "{name}, step {i}: leg");
        assert_eq!(g.target_waypoint_index, leg + 1, "{name}, step {i}: target");
        assert_eq!(g.status, status, "{name}, step {i}: status");
        assert_eq!(p.status(), status, "{name}, step {i}: planner status");
        assert_eq!(p.leg_index(), leg, "{name}, step {i}: planner leg");
        let target = THREE_LEGS[leg + 1];
        let distance = (v3(target[0], target[1], target[2])
            - v3(position[0], position[1], position[2]))
        .norm();
        assert_close(
            name,
            "distance to target",
            g.track.distance_to_target_m,
            distance,
            1e-9,
        );
        if status == Running {
            last_running = Some(g);
        } else if let Some(previous) = &last_running {
            // Complete keeps the last commands, whatever the vehicle does.
            assert_eq!(
                g.heading_cmd_rad, previous.heading_cmd_rad,
                "{name}, step {i}"
            );
            assert_eq!(g.pitch_cmd_rad, previous.pitch_cmd_rad, "{name}, step {i}");
            assert_eq!(g.forces.resultant.norm(), 0.0, "{name}, step {i}: forces");
        }
    }
}

#[test]
fn waypoints_switch_and_the_mission_completes() {
    use MissionStatus::{Complete, Running};
    let cases = [
        SwitchCase {
            name: "inside the acceptance radius of each end",
            steps: &[
                ([0.0, 0.0, 0.0], 0, Running),
                ([50.0, 3.0, 0.0], 0, Running),
                ([95.0, 0.0, 0.0], 1, Running),
                ([100.0, 50.0, 0.0], 1, Running),
                ([100.0, 95.0, 0.0], 2, Running),
                ([100.0, 100.0, 30.0], 2, Running),
                ([100.0, 100.0, 45.0], 2, Complete),
            ],
        },
        SwitchCase {
            name: "passing the leg end along the track, missing it laterally",
            steps: &[
                ([50.0, 0.0, 0.0], 0, Running),
                ([101.0, 30.0, 0.0], 1, Running),
                ([130.0, 101.0, 0.0], 2, Running),
                ([80.0, 120.0, 51.0], 2, Complete),
            ],
        },
        SwitchCase {
            name: "several legs in one cycle",
            steps: &[
                ([100.0, 100.0, 0.0], 2, Running),
                ([100.0, 100.0, 60.0], 2, Complete),
            ],
        },
        SwitchCase {
            name: "complete stays complete, with the last commands",
            steps: &[
                ([100.0, 100.0, 20.0], 2, Running),
                ([100.0, 100.0, 50.0], 2, Complete),
                ([0.0, 0.0, 0.0], 2, Complete),
                ([100.0, 100.0, 20.0], 2, Complete),
            ],
        },
    ];
    for case in &cases {
        check_switching(case);
    }
}

struct InputCase {
    name: &'static str,
    vehicle: VehicleInput,
    obstacles: Vec<ObstacleInput>,
    rejected: bool,
    invalid: usize,
    considered: usize,
}

fn check_inputs(case: &InputCase) {
    let name = case.name;
    let mut p = planner(config_with(&LEVEL_NORTH));
    // A first, valid cycle off the track (so the command is not trivially 0).
    let first = p.step(
        &vehicle([100.0, 20.0, 110.0], [3.0, 0.0, 0.0], 0.0, 0.0),
        &[],
    );
    let g = p.step(&case.vehicle, &case.obstacles);
    assert_eq!(g.vehicle_input_rejected, case.rejected, "{name}: rejected");
    assert_eq!(
        g.obstacles_invalid, case.invalid,
        "{name}: invalid obstacles"
    );
    assert_eq!(g.obstacle_count, case.considered, "{name}: considered");
    assert!(
        g.heading_cmd_rad.is_finite() && g.pitch_cmd_rad.is_finite(),
        "{name}: NaN out"
    );
    assert!(
        g.forces.resultant.iter().all(|c| c.is_finite()),
        "{name}: NaN force"
    );
    if case.rejected {
        let mut expected = first.clone();
        expected.vehicle_input_rejected = true;
        assert_eq!(g, expected, "{name}: not the previous output");
        // The planner's state is untouched: the next good cycle behaves as if nothing happened.
        let mut fresh = planner(config_with(&LEVEL_NORTH));
        fresh.step(
            &vehicle([100.0, 20.0, 110.0], [3.0, 0.0, 0.0], 0.0, 0.0),
            &[],
        );
        let next = cruising();
        assert_eq!(
            p.step(&next, &[]),
            fresh.step(&next, &[]),
            "{name}: state changed"
        );
    }
}

#[test]
fn non_finite_inputs_are_handled() {
    let good = cruising();
    let near = |id: u32| obstacle(id, [200.0, 10.0, 100.0], [0.0, 0.0, 0.0], 60.0);
    let with = |f: fn(&mut VehicleInput)| {
        let mut v = good;
        f(&mut v);
        v
    };
    let bad_obstacle = |f: fn(&mut ObstacleInput)| {
        let mut o = near(9);
        f(&mut o);
        o
    };
    let cases = [
        InputCase {
            name: "all good",
            vehicle: good,
            obstacles: vec![near(1)],
            rejected: false,
            invalid: 0,
            considered: 1,
        },
        InputCase {
            name: "vehicle position NaN",
            vehicle: with(|v| v.position_m.x = f64::NAN),
            obstacles: vec![near(1)],
            rejected: true,
            invalid: 0,
            considered: 0,
        },
        InputCase {
            name: "vehicle velocity infinite",
            vehicle: with(|v| v.velocity_mps.z = f64::INFINITY),
            obstacles: vec![],
            rejected: true,
            invalid: 0,
            considered: 0,
        },
        InputCase {
            name: "vehicle yaw NaN",
            vehicle: with(|v| v.yaw_rad = f64::NAN),
            obstacles: vec![],
            rejected: true,
            invalid: 0,
            considered: 0,
        },
        InputCase {
            name: "vehicle pitch -infinite",
            vehicle: with(|v| v.pitch_rad = f64::NEG_INFINITY),
            obstacles: vec![],
            rejected: true,
            invalid: 0,
            considered: 0,
        },
        InputCase {
            name: "obstacle position NaN",
            vehicle: good,
            obstacles: vec![bad_obstacle(|o| o.position_m.y = f64::NAN), near(1)],
            rejected: false,
            invalid: 1,
            considered: 1,
        },
        InputCase {
            name: "obstacle velocity infinite",
            vehicle: good,
            obstacles: vec![bad_obstacle(|o| o.velocity_mps.x = f64::INFINITY)],
            rejected: false,
            invalid: 1,
            considered: 0,
        },
        InputCase {
            name: "obstacle radius NaN and negative",
            vehicle: good,
            obstacles: vec![
                bad_obstacle(|o| o.radius_m = f64::NAN),
                bad_obstacle(|o| o.radius_m = -1.0),
            ],
            rejected: false,
            invalid: 2,
            considered: 0,
        },
        InputCase {
            name: "obstacle velocity deviation NaN and negative",
            vehicle: good,
            obstacles: vec![
                bad_obstacle(|o| o.velocity_std_mps = f64::NAN),
                bad_obstacle(|o| o.velocity_std_mps = -0.1),
                near(1),
            ],
            rejected: false,
            invalid: 2,
            considered: 1,
        },
    ];
    for case in &cases {
        check_inputs(case);
    }
}

#[test]
fn a_rejected_first_input_holds_the_first_leg_direction() {
    let mut p = planner(paper_config());
    let mut bad = cruising();
    bad.position_m.z = f64::NAN;
    let g = p.step(&bad, &[]);
    assert!(g.vehicle_input_rejected);
    assert_eq!(g.status, MissionStatus::Running);
    // The paper's leg runs north-west and dives at atan(1 / sqrt 2).
    assert_angle("first", "heading", g.heading_cmd_rad, -PI / 4.0, 1e-12);
    assert_close(
        "first",
        "pitch",
        g.pitch_cmd_rad,
        -(1.0f64 / 2f64.sqrt()).atan(),
        1e-12,
    );
}

#[test]
fn at_most_max_obstacles_are_read() {
    let cases = [
        ("exactly the capacity", MAX_OBSTACLES, MAX_OBSTACLES, 0),
        ("four too many", MAX_OBSTACLES + 4, MAX_OBSTACLES, 4),
        ("none", 0, 0, 0),
    ];
    for (name, given, considered, over) in cases {
        let mut p = planner(config_with(&LEVEL_NORTH));
        let obstacles: Vec<ObstacleInput> = (0..given)
            .map(|i| {
                let offset = i as f64;
                obstacle(
                    i as u32,
                    [200.0 + offset, offset, 100.0],
                    [0.0, 0.0, 0.0],
                    60.0,
                )
            })
            .collect();
        let g = p.step(&cruising(), &obstacles);
        assert_eq!(g.obstacle_count, considered, "{name}: considered");
        assert_eq!(g.obstacles_over_capacity, over, "{name}: over capacity");
        let ids: Vec<u32> = g.active_obstacles().iter().map(|t| t.geometry.id).collect();
        let want: Vec<u32> = (0..considered as u32).collect();
        assert_eq!(ids, want, "{name}: ids in input order");
    }
}

#[test]
fn pure_vff_ignores_the_track() {
    // track_magnitude = 0: off the track, the command heads straight for the waypoint.
    let mut config = config_with(&LEVEL_NORTH);
    config.algorithm = Algorithm::Vff(VffConfig {
        track_magnitude: 0.0,
        ..VffConfig::default()
    });
    let mut p = planner(config);
    let g = p.step(
        &vehicle([100.0, 50.0, 100.0], [3.0, 0.0, 0.0], 0.0, 0.0),
        &[],
    );
    assert_eq!(g.forces.track.norm(), 0.0);
    assert_eq!(g.beta.horizontal, 0.0);
    let want = (-50.0f64).atan2(900.0);
    assert_angle("pure VFF", "heading", g.heading_cmd_rad, want, 1e-12);
    // With track keeping the command turns further toward the track.
    let mut keeping = planner(config_with(&LEVEL_NORTH));
    let k = keeping.step(
        &vehicle([100.0, 50.0, 100.0], [3.0, 0.0, 0.0], 0.0, 0.0),
        &[],
    );
    assert!(
        k.heading_cmd_rad < want,
        "track keeping does not pull toward the track"
    );
    assert_close(
        "track keeping",
        "cross-track right",
        k.track.cross_track_right_m,
        50.0,
        1e-9,
    );
}
