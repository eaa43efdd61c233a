//! Closed loop on the paper's scenarios with a kinematic vehicle: a point moving at the paper's
//! 3 m/s whose heading and pitch follow the commands through a first-order lag (optionally
//! rate-limited, like a real vehicle's turn rate). Checks that the vehicle reaches the last
//! waypoint without its circle (20 m) meeting an obstacle sphere (60 m), and prints the
//! measured figures (`cargo test -p auv-planner --test closed_loop -- --nocapture`).

mod common;

use auv_planner::{
    wrap_angle, Algorithm, MissionStatus, ObstacleInput, Planner, PlannerConfig, VehicleInput,
    VffConfig,
};
use common::*;
use nalgebra::Vector3;

/// The paper's surge speed, m/s.
const SPEED_MPS: f64 = 3.0;
/// Integration and control step, s.
const DT_S: f64 = 0.1;
/// Give up after this long, s (the track is 693 m: about 230 s at 3 m/s).
const TIME_LIMIT_S: f64 = 1500.0;
/// The paper's obstacle radius, m.
const OBSTACLE_RADIUS_M: f64 = 60.0;
/// The paper's start (Figs. 16, 17), NED.
const START_M: [f64; 3] = [120.0, -150.0, 120.0];

#[derive(Debug, Clone, Copy)]
struct Lag {
    /// Time constant of heading and pitch, s.
    tau_s: f64,
    /// Limit of the heading and pitch rates, rad/s (None: pure first-order lag).
    max_rate_radps: Option<f64>,
}

/// Pure first-order lag.
const LAG: Lag = Lag {
    tau_s: 5.0,
    max_rate_radps: None,
};
/// First-order lag with the rate limited to 0.1 rad/s (5.7 deg/s).
const LAG_RATE_LIMITED: Lag = Lag {
    tau_s: 5.0,
    max_rate_radps: Some(0.1),
};

/// Obstacle centre and velocity at t = 0, NED.
type ObstacleStart = ([f64; 3], [f64; 3]);

/// Fig. 16: one static obstacle on the track (paper z = -300 m is NED z = 300 m).
const FIG16: &[ObstacleStart] = &[([300.0, -300.0, 300.0], [0.0, 0.0, 0.0])];
/// Fig. 17: two moving obstacles from the same point (paper velocities, z negated).
const FIG17: &[ObstacleStart] = &[
    ([300.0, -327.0, 310.0], [-2.5, 1.0, -2.0]),
    ([300.0, -327.0, 310.0], [-0.6, 2.0, -1.2]),
];

struct Scenario {
    name: &'static str,
    /// VFF with this track magnitude, or (None) the MVFF with its defaults.
    track_magnitude: Option<f64>,
    obstacles: &'static [ObstacleStart],
    lag: Lag,
}

#[derive(Debug, Clone, PartialEq)]
struct Outcome {
    completed: bool,
    time_s: f64,
    final_distance_m: f64,
    /// Per obstacle: the least centre distance minus both radii, m.
    min_clearance_m: Vec<f64>,
    /// RMS cross-track error before the first cycle with an obstacle inside the onset, m.
    rms_cross_track_approach_m: f64,
    /// RMS cross-track error after the last cycle with an obstacle inside the onset, m.
    rms_cross_track_return_m: f64,
    /// Cycles with an obstacle inside the onset.
    avoidance_cycles: usize,
    /// Largest cross-track error, m.
    max_cross_track_m: f64,
    path_length_m: f64,
}

fn config(track_magnitude: Option<f64>) -> PlannerConfig {
    let algorithm = match track_magnitude {
        Some(track_magnitude) => Algorithm::Vff(VffConfig {
            track_magnitude,
            ..VffConfig::default()
        }),
        None => Algorithm::Mvff(Box::default()),
    };
    PlannerConfig {
        algorithm,
        ..paper_config()
    }
}

fn follow(current: f64, command: f64, lag: Lag) -> f64 {
    let rate = wrap_angle(command - current) / lag.tau_s;
    let rate = match lag.max_rate_radps {
        Some(limit) => rate.clamp(-limit, limit),
        None => rate,
    };
    current + rate * DT_S
}

fn rms(squares: &[f64]) -> f64 {
    (squares.iter().sum::<f64>() / squares.len().max(1) as f64).sqrt()
}

fn simulate(scenario: &Scenario) -> Outcome {
    let config = config(scenario.track_magnitude);
    let vehicle_radius_m = config.vehicle_radius_m;
    let goal = Vector3::from(config.waypoints_m[1]);
    let mut planner =
        Planner::new(config).unwrap_or_else(|e| panic!("{}: config refused: {e}", scenario.name));
    // Start pointing along the first leg, as the planner's initial command does.
    let initial = planner.last_guidance().clone();
    let mut yaw = initial.heading_cmd_rad;
    let mut pitch = initial.pitch_cmd_rad;
    let mut position = Vector3::from(START_M);
    let mut min_clearance_m = vec![f64::INFINITY; scenario.obstacles.len()];
    // Squared cross-track errors: before the first avoidance cycle, and since the last one.
    let (mut approach, mut since_avoidance) = (Vec::new(), Vec::new());
    let mut avoidance_cycles = 0;
    let (mut max_cross_track_m, mut path_length_m) = (0.0f64, 0.0);
    let mut time_s = 0.0;
    let mut completed = false;
    while time_s < TIME_LIMIT_S {
        let velocity = SPEED_MPS
            * Vector3::new(
                pitch.cos() * yaw.cos(),
                pitch.cos() * yaw.sin(),
                -pitch.sin(),
            );
        let obstacles: Vec<ObstacleInput> = scenario
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, (p0, v))| {
                let centre = Vector3::from(*p0) + Vector3::from(*v) * time_s;
                obstacle(i as u32, centre.into(), *v, OBSTACLE_RADIUS_M)
            })
            .collect();
        for (clearance, obs) in min_clearance_m.iter_mut().zip(&obstacles) {
            let c = (obs.position_m - position).norm() - obs.radius_m - vehicle_radius_m;
            *clearance = clearance.min(c);
        }
        let input = VehicleInput {
            position_m: position,
            velocity_mps: velocity,
            yaw_rad: yaw,
            pitch_rad: pitch,
        };
        let g = planner.step(&input, &obstacles);
        if g.status == MissionStatus::Complete {
            completed = true;
            break;
        }
        max_cross_track_m = max_cross_track_m.max(g.track.cross_track_error_m);
        let error_sq = g.track.cross_track_error_m.powi(2);
        if g.obstacle_count > 0 {
            avoidance_cycles += 1;
            since_avoidance.clear();
        } else if avoidance_cycles == 0 {
            approach.push(error_sq);
        } else {
            since_avoidance.push(error_sq);
        }
        yaw = wrap_angle(follow(yaw, g.heading_cmd_rad, scenario.lag));
        pitch = follow(pitch, g.pitch_cmd_rad, scenario.lag);
        position += velocity * DT_S;
        path_length_m += velocity.norm() * DT_S;
        time_s += DT_S;
    }
    Outcome {
        completed,
        time_s,
        final_distance_m: (goal - position).norm(),
        min_clearance_m,
        rms_cross_track_approach_m: rms(&approach),
        rms_cross_track_return_m: rms(&since_avoidance),
        avoidance_cycles,
        max_cross_track_m,
        path_length_m,
    }
}

/// Runs a scenario, checks the outcome, returns it for comparisons.
fn check_closed_loop(scenario: &Scenario) -> Outcome {
    let name = scenario.name;
    let outcome = simulate(scenario);
    println!(
        "{name}: completed {} in {:.1} s, final distance {:.1} m, min clearance {:?} m, \
         cross-track RMS before avoidance {:.1} m, after it {:.1} m, max {:.1} m, \
         {:.1} s avoiding, path {:.0} m",
        outcome.completed,
        outcome.time_s,
        outcome.final_distance_m,
        outcome
            .min_clearance_m
            .iter()
            .map(|c| (c * 10.0).round() / 10.0)
            .collect::<Vec<_>>(),
        outcome.rms_cross_track_approach_m,
        outcome.rms_cross_track_return_m,
        outcome.max_cross_track_m,
        outcome.avoidance_cycles as f64 * DT_S,
        outcome.path_length_m,
    );
    assert!(outcome.completed, "{name}: did not finish: {outcome:?}");
    let acceptance = PlannerConfig::default().acceptance_radius_m;
    assert!(
        outcome.final_distance_m <= acceptance + SPEED_MPS * DT_S,
        "{name}: finished {:.1} m from the waypoint",
        outcome.final_distance_m
    );
    for (i, clearance) in outcome.min_clearance_m.iter().enumerate() {
        assert!(
            *clearance > 0.0,
            "{name}: vehicle circle met obstacle {i}: {outcome:?}"
        );
    }
    outcome
}

#[test]
fn fig16_static_obstacle_on_the_track() {
    let keeping = check_closed_loop(&Scenario {
        name: "Fig. 16, VFF + track keeping, lag",
        track_magnitude: Some(0.3),
        obstacles: FIG16,
        lag: LAG,
    });
    let keeping_limited = check_closed_loop(&Scenario {
        name: "Fig. 16, VFF + track keeping, rate-limited lag",
        track_magnitude: Some(0.3),
        obstacles: FIG16,
        lag: LAG_RATE_LIMITED,
    });
    let pure = check_closed_loop(&Scenario {
        name: "Fig. 16, pure VFF, rate-limited lag",
        track_magnitude: Some(0.0),
        obstacles: FIG16,
        lag: LAG_RATE_LIMITED,
    });
    // Track keeping keeps the track better where nothing is to be avoided.
    for with_track in [&keeping, &keeping_limited] {
        assert!(
            with_track.rms_cross_track_approach_m < pure.rms_cross_track_approach_m,
            "approach: track keeping {:.1} m vs pure VFF {:.1} m",
            with_track.rms_cross_track_approach_m,
            pure.rms_cross_track_approach_m
        );
        assert!(
            with_track.rms_cross_track_return_m < pure.rms_cross_track_return_m,
            "return: track keeping {:.1} m vs pure VFF {:.1} m",
            with_track.rms_cross_track_return_m,
            pure.rms_cross_track_return_m
        );
    }
}

#[test]
fn fig17_two_moving_obstacles() {
    for scenario in [
        Scenario {
            name: "Fig. 17, VFF + track keeping, rate-limited lag",
            track_magnitude: Some(0.3),
            obstacles: FIG17,
            lag: LAG_RATE_LIMITED,
        },
        Scenario {
            name: "Fig. 17, pure VFF, rate-limited lag",
            track_magnitude: Some(0.0),
            obstacles: FIG17,
            lag: LAG_RATE_LIMITED,
        },
    ] {
        check_closed_loop(&scenario);
    }
}

/// The MVFF's defaults were tuned on the real stack (the NPS AUV II plant and the paper's PID
/// autopilot); this point-mass vehicle only checks what must hold for any reasonable one:
/// it finishes, it never enters an obstacle's sphere, and after avoiding it is back on the
/// track sooner than plain VFF.
#[test]
fn mvff_avoids_and_returns() {
    for (name, obstacles) in [
        ("Fig. 16, MVFF, rate-limited lag", FIG16),
        ("Fig. 17, MVFF, rate-limited lag", FIG17),
    ] {
        let outcome = simulate(&Scenario {
            name,
            track_magnitude: None,
            obstacles,
            lag: LAG_RATE_LIMITED,
        });
        let pure = simulate(&Scenario {
            name: "pure VFF",
            track_magnitude: Some(0.0),
            obstacles,
            lag: LAG_RATE_LIMITED,
        });
        println!("{name}: {outcome:?}");
        assert!(outcome.completed, "{name}: did not finish: {outcome:?}");
        for (i, clearance) in outcome.min_clearance_m.iter().enumerate() {
            // Centre distance minus both radii: above -vehicle_radius the sphere was not entered.
            let vehicle_radius_m = PlannerConfig::default().vehicle_radius_m;
            assert!(
                *clearance > -vehicle_radius_m,
                "{name}: entered the sphere of obstacle {i}: {outcome:?}"
            );
        }
        assert!(
            outcome.rms_cross_track_return_m < pure.rms_cross_track_return_m,
            "{name}: return RMS {:.1} m, pure VFF {:.1} m",
            outcome.rms_cross_track_return_m,
            pure.rms_cross_track_return_m
        );
    }
}

#[test]
fn closed_loop_is_deterministic() {
    let scenario = Scenario {
        name: "determinism",
        track_magnitude: Some(0.3),
        obstacles: FIG17,
        lag: LAG,
    };
    assert_eq!(simulate(&scenario), simulate(&scenario));
}
