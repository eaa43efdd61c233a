//! The plant's validation, the way the field validates a vehicle model: sign conventions, steady
//! speed, turning circle, actuator limits, configuration checks and the obstacle world. Each
//! table is run by one `check...` helper that names the failing case.

use std::f64::consts::PI;

use nalgebra::Vector3;

use crate::*;

// ------------------------------------------------------------------ open-loop manoeuvres

/// One recorded run: the state before the first step and after every step.
struct Run {
    dt_s: f64,
    states: Vec<VehicleState>,
}

impl Run {
    fn last(&self) -> &VehicleState {
        &self.states[self.states.len() - 1]
    }
    fn first(&self) -> &VehicleState {
        &self.states[0]
    }
    /// The states at or after `t_s`.
    fn after(&self, t_s: f64) -> impl Iterator<Item = &VehicleState> {
        self.states.iter().filter(move |s| s.time_s >= t_s - 1e-9)
    }
    /// Largest |fin angle change| / dt over the run, deg/s, of the fin picked by `fin`.
    fn max_fin_rate_dps(&self, fin: fn(&VehicleState) -> f64) -> f64 {
        self.states
            .windows(2)
            .map(|w| ((fin(&w[1]) - fin(&w[0])) / self.dt_s).abs().to_degrees())
            .fold(0.0, f64::max)
    }
    /// Largest |fin angle| over the run, deg.
    fn max_fin_deg(&self, fin: fn(&VehicleState) -> f64) -> f64 {
        self.states
            .iter()
            .map(|s| fin(s).abs().to_degrees())
            .fold(0.0, f64::max)
    }
    /// Horizontal turning diameter from the track after `t_s`: the mean of the north and east
    /// extents of the path, m.
    fn turning_diameter_m(&self, t_s: f64) -> f64 {
        let extent = |axis: usize| {
            let (lo, hi) = self.after(t_s).fold((f64::MAX, f64::MIN), |(lo, hi), s| {
                (lo.min(s.position_m[axis]), hi.max(s.position_m[axis]))
            });
            hi - lo
        };
        (extent(0) + extent(1)) / 2.0
    }
}

fn rudder(s: &VehicleState) -> f64 {
    s.rudder_rad
}
fn stern(s: &VehicleState) -> f64 {
    s.stern_rad
}

/// One measured number of a run and the inclusive range it must fall in.
struct Check {
    what: &'static str,
    measure: fn(&Run) -> f64,
    expect: (f64, f64),
}

/// A manoeuvre (run once) and the checks made on it.
struct Case {
    name: &'static str,
    /// Start speed, m/s.
    start_speed_mps: f64,
    /// Fin demand as a function of time, rad.
    demand: fn(f64) -> FinDemand,
    duration_s: f64,
    checks: &'static [Check],
}

const CONTROL_DT_S: f64 = 0.1;

fn start(speed_mps: f64) -> InitialCondition {
    InitialCondition {
        position_m: [0.0, 0.0, 50.0],
        yaw_rad: 0.0,
        pitch_rad: 0.0,
        speed_mps,
    }
}

fn simulate(config: PlantConfig, case: &Case) -> Run {
    let mut plant = Plant::new(config, start(case.start_speed_mps)).unwrap();
    let mut states = vec![*plant.state()];
    let steps = (case.duration_s / CONTROL_DT_S).round() as usize;
    for _ in 0..steps {
        let demand = (case.demand)(plant.state().time_s);
        plant.step(demand, CONTROL_DT_S).unwrap();
        states.push(*plant.state());
    }
    Run {
        dt_s: CONTROL_DT_S,
        states,
    }
}

/// Runs every case with the default config and asserts each of its measurements is in range;
/// prints the measured numbers (`cargo test -- --nocapture`).
fn check(cases: &[Case]) {
    let mut failures = Vec::new();
    for case in cases {
        let run = simulate(PlantConfig::default(), case);
        for c in case.checks {
            let value = (c.measure)(&run);
            let (lo, hi) = c.expect;
            println!(
                "{}: {:<50} {value:>12.6}   expected [{lo}, {hi}]",
                case.name, c.what
            );
            if !(lo..=hi).contains(&value) {
                failures.push(format!(
                    "{}: {}: {value} not in [{lo}, {hi}]",
                    case.name, c.what
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "failed cases:\n{}",
        failures.join("\n")
    );
}

fn deg(d: f64) -> f64 {
    d.to_radians()
}

fn no_fins(_: f64) -> FinDemand {
    FinDemand::default()
}

/// A fin command beyond the limit (the plant saturates it).
const OVER_LIMIT_RAD: f64 = 1.0;

const STRAIGHT_AND_LEVEL: Check = Check {
    what: "no drift off the line: |y| + |z - z0| (m)",
    measure: |run| {
        let p = run.last().position_m - run.first().position_m;
        p[1].abs() + p[2].abs()
    },
    expect: (0.0, 1e-9),
};

#[test]
fn sign_conventions() {
    check(&[
        Case {
            name: "rudder +5 deg",
            start_speed_mps: 3.0,
            demand: |_| FinDemand {
                rudder_rad: deg(5.0),
                stern_rad: 0.0,
            },
            duration_s: 10.0,
            checks: &[
                Check {
                    what: "yaw rate r (rad/s) < 0: turns to port",
                    measure: |run| run.last().rates_body_radps[2],
                    expect: (-1.0, -0.01),
                },
                Check {
                    what: "heading change (deg) < 0",
                    measure: |run| run.last().yaw_rad().to_degrees(),
                    expect: (-90.0, -5.0),
                },
            ],
        },
        Case {
            name: "rudder -5 deg",
            start_speed_mps: 3.0,
            demand: |_| FinDemand {
                rudder_rad: deg(-5.0),
                stern_rad: 0.0,
            },
            duration_s: 10.0,
            checks: &[
                Check {
                    what: "yaw rate r (rad/s) > 0: turns to starboard",
                    measure: |run| run.last().rates_body_radps[2],
                    expect: (0.01, 1.0),
                },
                Check {
                    what: "heading change (deg) > 0",
                    measure: |run| run.last().yaw_rad().to_degrees(),
                    expect: (5.0, 90.0),
                },
            ],
        },
        Case {
            name: "stern +5 deg",
            start_speed_mps: 3.0,
            demand: |_| FinDemand {
                rudder_rad: 0.0,
                stern_rad: deg(5.0),
            },
            duration_s: 10.0,
            checks: &[
                Check {
                    what: "pitch rate q (rad/s) < 0: nose down",
                    measure: |run| run.last().rates_body_radps[1],
                    expect: (-1.0, -0.01),
                },
                Check {
                    what: "pitch (deg) < 0",
                    measure: |run| run.last().pitch_rad().to_degrees(),
                    expect: (-45.0, -2.0),
                },
                Check {
                    what: "depth change (m) > 0: dives",
                    measure: |run| run.last().depth_m() - run.first().depth_m(),
                    expect: (1.0, 30.0),
                },
            ],
        },
        Case {
            name: "stern -5 deg",
            start_speed_mps: 3.0,
            demand: |_| FinDemand {
                rudder_rad: 0.0,
                stern_rad: deg(-5.0),
            },
            duration_s: 10.0,
            checks: &[
                Check {
                    what: "pitch rate q (rad/s) > 0: nose up",
                    measure: |run| run.last().rates_body_radps[1],
                    expect: (0.01, 1.0),
                },
                Check {
                    what: "depth change (m) < 0: climbs",
                    measure: |run| run.last().depth_m() - run.first().depth_m(),
                    expect: (-30.0, -1.0),
                },
            ],
        },
        Case {
            name: "fins at zero",
            start_speed_mps: 3.0,
            demand: no_fins,
            duration_s: 20.0,
            checks: &[STRAIGHT_AND_LEVEL],
        },
    ]);
}

#[test]
fn steady_speed() {
    check(&[
        Case {
            name: "from 3 m/s, fins at zero",
            start_speed_mps: 3.0,
            demand: no_fins,
            duration_s: 30.0,
            checks: &[
                Check {
                    what: "surge at 30 s (m/s)",
                    measure: |run| run.last().velocity_body_mps[0],
                    expect: (3.0 - 1e-9, 3.0 + 1e-9),
                },
                Check {
                    what: "shaft (rpm): the self-propulsion point",
                    measure: |run| radps_to_rpm(run.last().propeller_radps),
                    expect: (2387.0, 2388.0),
                },
                STRAIGHT_AND_LEVEL,
            ],
        },
        Case {
            name: "from rest, fins at zero",
            start_speed_mps: 0.0,
            demand: no_fins,
            duration_s: 60.0,
            checks: &[
                Check {
                    what: "surge at 60 s (m/s)",
                    measure: |run| run.last().velocity_body_mps[0],
                    expect: (2.99, 3.01),
                },
                Check {
                    what: "largest surge (m/s): overshoot small",
                    measure: |run| {
                        run.states
                            .iter()
                            .map(|s| s.velocity_body_mps[0])
                            .fold(0.0, f64::max)
                    },
                    expect: (3.0, 3.06),
                },
                Check {
                    what: "largest shaft speed (rpm): at the 4000 rpm limit",
                    measure: |run| {
                        run.states
                            .iter()
                            .map(|s| radps_to_rpm(s.propeller_radps))
                            .fold(0.0, f64::max)
                    },
                    expect: (3999.0, 4000.0 + 1e-9),
                },
            ],
        },
    ]);
}

/// The turn is steady (speed, rates) after this time, s.
const TURN_STEADY_S: f64 = 50.0;

/// Steady turning diameter from the horizontal speed and the heading rate at the end of the
/// run, `2 V_h / psi_dot`, m.
fn diameter_from_rates_m(run: &Run) -> f64 {
    let s = run.last();
    let v = s.velocity_ned_mps();
    let (phi, theta) = (s.roll_rad(), s.pitch_rad());
    let (q, r) = (s.rates_body_radps[1], s.rates_body_radps[2]);
    let psi_dot = (q * phi.sin() + r * phi.cos()) / theta.cos();
    2.0 * v[0].hypot(v[1]) / psi_dot.abs()
}

#[test]
fn turning_circle() {
    // Measured with the default config (RK4 0.01 s): steady horizontal diameter 28.5 m
    // (5.4 L) at 23 deg rudder, yaw rate 0.202 rad/s, roll 11.6 deg outboard, pitch 13.1 deg
    // nose up (the model's turn-induced pitch; fins free, the vehicle climbs ~0.6 m/s), shaft
    // 3804 rpm to hold 3 m/s. A torpedo AUV's full-rudder diameter is a few vehicle lengths;
    // the published NPS AUV II coefficients give 5.4 L. Pinned at +-1 m.
    check(&[
        Case {
            name: "23 deg rudder",
            start_speed_mps: 3.0,
            demand: |_| FinDemand {
                rudder_rad: deg(23.0),
                stern_rad: 0.0,
            },
            // One full circle (period ~31 s) after the turn is steady.
            duration_s: TURN_STEADY_S + 35.0,
            checks: &[
                Check {
                    what: "steady turning diameter from the track (m)",
                    measure: |run| run.turning_diameter_m(TURN_STEADY_S),
                    expect: (27.5, 29.5),
                },
                Check {
                    what: "steady turning diameter from 2 V / psi_dot (m)",
                    measure: diameter_from_rates_m,
                    expect: (27.5, 29.5),
                },
                Check {
                    what: "steady turning diameter in vehicle lengths",
                    measure: |run| run.turning_diameter_m(TURN_STEADY_S) / coefficients::LENGTH_M,
                    expect: (2.0, 8.0),
                },
                Check {
                    what: "yaw rate r (rad/s)",
                    measure: |run| run.last().rates_body_radps[2],
                    expect: (-0.21, -0.19),
                },
                Check {
                    what: "surge held in the turn (m/s)",
                    measure: |run| run.last().velocity_body_mps[0],
                    expect: (2.99, 3.01),
                },
                Check {
                    what: "lowest surge in the turn (m/s)",
                    measure: |run| {
                        run.states
                            .iter()
                            .map(|s| s.velocity_body_mps[0])
                            .fold(f64::MAX, f64::min)
                    },
                    expect: (2.8, 3.0),
                },
                Check {
                    what: "shaft speed in the turn (rpm) < 4000 limit",
                    measure: |run| radps_to_rpm(run.last().propeller_radps),
                    expect: (3700.0, 3900.0),
                },
                Check {
                    what: "yaw stays wrapped: max |yaw| (rad) <= pi",
                    measure: |run| {
                        run.states
                            .iter()
                            .map(|s| s.yaw_rad().abs())
                            .fold(0.0, f64::max)
                    },
                    expect: (3.0, PI),
                },
            ],
        },
        Case {
            name: "5 deg rudder",
            start_speed_mps: 3.0,
            demand: |_| FinDemand {
                rudder_rad: deg(5.0),
                stern_rad: 0.0,
            },
            duration_s: 60.0,
            checks: &[Check {
                what: "steady turning diameter from 2 V / psi_dot (m)",
                measure: diameter_from_rates_m,
                expect: (105.0, 115.0),
            }],
        },
    ]);
}

/// Fins commanded beyond the limit, reversed at 4 s.
fn bang_bang(t: f64) -> FinDemand {
    let sign = if t < 4.0 { 1.0 } else { -1.0 };
    FinDemand {
        rudder_rad: sign * OVER_LIMIT_RAD,
        stern_rad: -sign * OVER_LIMIT_RAD,
    }
}

const RATE_TOL: f64 = 1e-9;

#[test]
fn fin_limits() {
    check(&[
        Case {
            name: "fins beyond the limit, reversed at 4 s",
            start_speed_mps: 3.0,
            demand: bang_bang,
            duration_s: 12.0,
            checks: &[
                Check {
                    what: "rudder max rate (deg/s) <= 10",
                    measure: |run| run.max_fin_rate_dps(rudder),
                    expect: (9.9, 10.0 + RATE_TOL),
                },
                Check {
                    what: "stern max rate (deg/s) <= 10",
                    measure: |run| run.max_fin_rate_dps(stern),
                    expect: (9.9, 10.0 + RATE_TOL),
                },
                Check {
                    what: "rudder max |angle| (deg) == 23",
                    measure: |run| run.max_fin_deg(rudder),
                    expect: (23.0 - 1e-6, 23.0 + RATE_TOL),
                },
                Check {
                    what: "stern max |angle| (deg) == 23",
                    measure: |run| run.max_fin_deg(stern),
                    expect: (23.0 - 1e-6, 23.0 + RATE_TOL),
                },
                Check {
                    what: "rudder at 1 s (deg): slew-limited from 0",
                    measure: |run| run.states[10].rudder_rad.to_degrees(),
                    expect: (10.0 - RATE_TOL, 10.0 + RATE_TOL),
                },
                Check {
                    what: "rudder at 9 s (deg): -23 reached after reversal",
                    measure: |run| run.states[90].rudder_rad.to_degrees(),
                    expect: (-23.0 - RATE_TOL, -22.9),
                },
            ],
        },
        Case {
            name: "rudder step of 1 deg",
            start_speed_mps: 3.0,
            demand: |_| FinDemand {
                rudder_rad: deg(1.0),
                stern_rad: 0.0,
            },
            duration_s: 0.1,
            checks: &[Check {
                // First-order lag of 0.1 s: 1 - 1/e of the step after one time constant.
                what: "angle after 0.1 s (deg): first-order lag",
                measure: |run| run.last().rudder_rad.to_degrees(),
                expect: (0.63, 0.64),
            }],
        },
    ]);
}

// ------------------------------------------------------------------ integration quality

#[test]
fn integration_is_deterministic_and_converged() {
    let case = Case {
        name: "fins reversed",
        start_speed_mps: 3.0,
        demand: bang_bang,
        duration_s: 20.0,
        checks: &[],
    };
    let a = simulate(PlantConfig::default(), &case);
    let b = simulate(PlantConfig::default(), &case);
    assert_eq!(
        a.states, b.states,
        "same inputs, same trajectory, bit for bit"
    );
    let fine = PlantConfig {
        rk4_substep_s: 0.0025,
        ..PlantConfig::default()
    };
    let c = simulate(fine, &case);
    let gap = (a.last().position_m - c.last().position_m).norm();
    assert!(gap < 1e-2, "0.01 s vs 0.0025 s substep differ by {gap} m");
}

// ------------------------------------------------------------------ validation

type Mutation = fn(&mut PlantConfig, &mut InitialCondition);

/// Builds a plant from the default config and start after `mutate`, and asserts it is refused
/// with a message containing `expect`, or accepted when `expect` is `None`.
fn check_new(cases: &[(&str, Mutation, Option<&str>)]) {
    let mut failures = Vec::new();
    for (name, mutate, expect) in cases {
        let mut config = PlantConfig::default();
        let mut initial = start(3.0);
        mutate(&mut config, &mut initial);
        let got = Plant::new(config, initial)
            .map(|_| ())
            .map_err(|e| e.to_string());
        let ok = match (expect, &got) {
            (None, Ok(())) => true,
            (Some(text), Err(message)) => message.contains(text),
            _ => false,
        };
        if !ok {
            failures.push(format!("{name}: expected {expect:?}, got {got:?}"));
        }
    }
    assert!(
        failures.is_empty(),
        "failed cases:\n{}",
        failures.join("\n")
    );
}

#[test]
fn config_validation() {
    check_new(&[
        ("default", |_, _| {}, None),
        (
            "NaN fin limit",
            |c, _| c.fin_limit_deg = f64::NAN,
            Some("`fin_limit_deg` is NaN, not a finite"),
        ),
        (
            "infinite substep",
            |c, _| c.rk4_substep_s = f64::INFINITY,
            Some("`rk4_substep_s` is inf, not a finite"),
        ),
        (
            "zero fin rate",
            |c, _| c.fin_rate_limit_dps = 0.0,
            Some("`fin_rate_limit_dps` is 0, must be positive"),
        ),
        (
            "negative surge speed",
            |c, _| c.surge_speed_mps = -3.0,
            Some("`surge_speed_mps` is -3, must be positive"),
        ),
        (
            "negative fin time constant",
            |c, _| c.fin_time_constant_s = -0.1,
            Some("`fin_time_constant_s` is -0.1, must be positive"),
        ),
        (
            "zero speed-loop gain",
            |c, _| c.speed_loop_ki_rpm_per_m = 0.0,
            Some("`speed_loop_ki_rpm_per_m` is 0, must be positive"),
        ),
        (
            "zero max step",
            |c, _| c.max_step_s = 0.0,
            Some("`max_step_s` is 0, must be positive"),
        ),
        (
            "fin limit 35 deg beyond hardware",
            |c, _| c.fin_limit_deg = 35.0,
            Some("35 deg, beyond the 30 deg"),
        ),
        (
            "fin limit 30 deg accepted",
            |c, _| c.fin_limit_deg = 30.0,
            None,
        ),
        (
            "substep 0.1 s too coarse",
            |c, _| c.rk4_substep_s = 0.1,
            Some("`rk4_substep_s` is 0.1 s, above the 0.05 s"),
        ),
        (
            "substep longer than half the fin lag",
            |c, _| {
                c.fin_time_constant_s = 0.015;
            },
            Some("half the smallest actuator time constant"),
        ),
        (
            "substep longer than max step",
            |c, _| c.max_step_s = 0.005,
            Some("`max_step_s`"),
        ),
        (
            "the model's own 1500 rpm limit cannot reach 3 m/s",
            |c, _| c.propeller_max_rpm = 1500.0,
            Some("below the 2387 rpm needed"),
        ),
        (
            "NaN start position",
            |_, i| i.position_m[1] = f64::NAN,
            Some("`position_m[1]` is NaN"),
        ),
        (
            "negative start speed",
            |_, i| i.speed_mps = -1.0,
            Some("`speed_mps` is -1 m/s"),
        ),
        (
            "start pitch 90 deg",
            |_, i| i.pitch_rad = PI / 2.0,
            Some("`pitch_rad`"),
        ),
        ("start at rest accepted", |_, i| i.speed_mps = 0.0, None),
    ]);
}

#[test]
fn config_serde() {
    let json = serde_json::to_string(&PlantConfig::default()).unwrap();
    let back: PlantConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, PlantConfig::default());
    let partial: PlantConfig = serde_json::from_str(r#"{"fin_limit_deg": 20.0}"#).unwrap();
    assert_eq!(
        partial,
        PlantConfig {
            fin_limit_deg: 20.0,
            ..PlantConfig::default()
        }
    );
    let unknown = serde_json::from_str::<PlantConfig>(r#"{"fin_limit": 20.0}"#);
    assert!(unknown.unwrap_err().to_string().contains("unknown field"));
    // TOML, the launch files' format.
    let text = toml::to_string(&PlantConfig::default()).unwrap();
    assert_eq!(
        toml::from_str::<PlantConfig>(&text).unwrap(),
        PlantConfig::default()
    );
    let initial = start(3.0);
    let text = toml::to_string(&initial).unwrap();
    assert_eq!(toml::from_str::<InitialCondition>(&text).unwrap(), initial);
    assert!(toml::from_str::<PlantConfig>("surge_speed = 3.0").is_err());
}

#[test]
fn step_errors_leave_the_state_alone() {
    let cases: &[(&str, FinDemand, f64, Option<&str>)] = &[
        (
            "dt NaN",
            FinDemand::default(),
            f64::NAN,
            Some("not a finite"),
        ),
        ("dt negative", FinDemand::default(), -0.1, Some("negative")),
        (
            "dt too long",
            FinDemand::default(),
            2.0,
            Some("longer than"),
        ),
        (
            "rudder NaN",
            FinDemand {
                rudder_rad: f64::NAN,
                stern_rad: 0.0,
            },
            0.1,
            Some("`rudder_rad`"),
        ),
        (
            "stern infinite",
            FinDemand {
                rudder_rad: 0.0,
                stern_rad: f64::INFINITY,
            },
            0.1,
            Some("`stern_rad`"),
        ),
        ("dt zero is a no-op", FinDemand::default(), 0.0, None),
    ];
    for (name, demand, dt, expect) in cases {
        let mut plant = Plant::new(PlantConfig::default(), start(3.0)).unwrap();
        let before = *plant.state();
        let got = plant.step(*demand, *dt).map_err(|e| e.to_string());
        match (expect, &got) {
            (None, Ok(())) => {}
            (Some(text), Err(message)) if message.contains(text) => {}
            _ => panic!("{name}: expected {expect:?}, got {got:?}"),
        }
        assert_eq!(*plant.state(), before, "{name}: state changed");
    }
}

// ------------------------------------------------------------------ world

fn obstacle(id: u32, position: [f64; 3], velocity: [f64; 3], radius_m: f64) -> Obstacle {
    Obstacle {
        id,
        position_m: Vector3::from(position),
        velocity_mps: Vector3::from(velocity),
        radius_m,
    }
}

/// Steps a world through `steps` and asserts every obstacle is at `p0 + v T`.
fn check_world(cases: &[(&str, Vec<Obstacle>, Vec<f64>)]) {
    for (name, obstacles, steps) in cases {
        let mut world = World::new(obstacles.clone()).unwrap();
        for dt in steps {
            world.step(*dt).unwrap();
        }
        let total: f64 = steps.iter().sum();
        assert!((world.time_s() - total).abs() < 1e-9, "{name}: time");
        for (now, start) in world.obstacles().iter().zip(obstacles) {
            let expect = start.position_m + start.velocity_mps * total;
            let gap = (now.position_m - expect).norm();
            assert!(gap < 1e-9, "{name}: obstacle {} off by {gap} m", start.id);
            assert_eq!(now.velocity_mps, start.velocity_mps, "{name}: velocity");
            assert_eq!((now.id, now.radius_m), (start.id, start.radius_m), "{name}");
        }
    }
}

#[test]
fn world_obstacles_move_at_constant_velocity() {
    // Paper Fig. 17's two moving obstacles (paper z up; NED z = -paper z).
    let fig17 = vec![
        obstacle(1, [300.0, -327.0, 310.0], [-2.5, 1.0, -2.0], 60.0),
        obstacle(2, [300.0, -327.0, 310.0], [-0.6, 2.0, -1.2], 60.0),
    ];
    check_world(&[
        ("empty world", vec![], vec![0.1; 10]),
        (
            "static obstacle (Fig. 16)",
            vec![obstacle(7, [300.0, -300.0, 300.0], [0.0; 3], 60.0)],
            vec![0.1; 1000],
        ),
        (
            "Fig. 17, 100 000 steps of 0.1 s",
            fig17.clone(),
            vec![0.1; 100_000],
        ),
        (
            "Fig. 17, uneven steps",
            fig17,
            vec![0.0, 0.3, 1.7, 0.01, 60.0],
        ),
    ]);
}

#[test]
fn world_validation() {
    let bad: &[(&str, Vec<Obstacle>, &str)] = &[
        (
            "zero radius",
            vec![obstacle(1, [0.0; 3], [0.0; 3], 0.0)],
            "radius 0 m must be positive",
        ),
        (
            "NaN position",
            vec![obstacle(1, [f64::NAN, 0.0, 0.0], [0.0; 3], 1.0)],
            "`position_m` is not finite",
        ),
        (
            "infinite velocity",
            vec![obstacle(1, [0.0; 3], [0.0, f64::INFINITY, 0.0], 1.0)],
            "`velocity_mps` is not finite",
        ),
        (
            "duplicate id",
            vec![
                obstacle(3, [0.0; 3], [0.0; 3], 1.0),
                obstacle(3, [1.0; 3], [0.0; 3], 1.0),
            ],
            "id 3 appears more than once",
        ),
    ];
    for (name, obstacles, text) in bad {
        let message = World::new(obstacles.clone()).unwrap_err().to_string();
        assert!(message.contains(text), "{name}: {message}");
    }
    let mut world = World::new(vec![obstacle(1, [0.0; 3], [1.0; 3], 1.0)]).unwrap();
    let before = world.clone();
    assert!(world.step(-1.0).is_err());
    assert!(world.step(f64::NAN).is_err());
    assert_eq!(world, before);
}

#[test]
fn obstacle_serde() {
    let o: Obstacle = serde_json::from_str(
        r#"{"id": 4, "position_m": [1.0, 2.0, 3.0], "velocity_mps": [0.0, 0.5, 0.0], "radius_m": 60.0}"#,
    )
    .unwrap();
    assert_eq!(o, obstacle(4, [1.0, 2.0, 3.0], [0.0, 0.5, 0.0], 60.0));
    assert!(serde_json::from_str::<Obstacle>(
        r#"{"id": 4, "position_m": [1, 2, 3], "velocity_mps": [0, 0, 0], "radius_m": 1, "mass": 2}"#
    )
    .is_err());
}

// ------------------------------------------------------------------ the model against sources

/// The diagonal of the inverse mass matrix printed in \[MSS] `npsauv.m` (2001 revision, which
/// expands `inv(M)` by hand with m = 5454.54 kg; this model has m = W/g = 5443 kg), 1/kg and
/// 1/(kg m^2), against this model's, within 1 %.
#[test]
fn mass_matrix_matches_mss() {
    let model = crate::dynamics::Model::new(&PlantConfig::default()).unwrap();
    let published = [1.662e-4, 1.052e-4, 4.315e-5, 2.431e-4, 2.049e-5, 4.838e-5];
    for (i, p) in published.iter().enumerate() {
        let ours = model.mass_inverse()[(i, i)];
        assert!(
            (ours / p - 1.0).abs() < 0.01,
            "M^-1[{i}][{i}] = {ours}, MSS {p}"
        );
    }
}

/// The body accelerations at one arbitrary state (all velocities, rates and angles non-zero,
/// shaft off the self-propulsion point), against an independent transcription of the \[MSS]
/// 2001 force expressions with this module's constants, cross-flow strips and mass matrix,
/// made while writing this model (pins the transcription against regressions).
#[test]
fn accelerations_match_independent_transcription() {
    use crate::dynamics::{Commands, Model, StateVector};
    let model = Model::new(&PlantConfig::default()).unwrap();
    let state = [
        2.8, 0.6, -0.04, 0.03, -0.04, 0.19, 0.0, 0.0, 0.0, 0.2, 0.2, 1.0, -0.4, 0.1, 300.0, 0.0,
    ];
    let x = StateVector::from_column_slice(&state);
    let commands = Commands {
        rudder_rad: 0.0,
        stern_rad: 0.0,
    };
    let d = model.derivative(&x, &commands);
    let expected: [f64; 6] = [
        1.893865688e-1,
        -6.002085528e-1,
        -1.049456966e-6,
        -1.855542808e-1,
        -1.164064690e-2,
        -8.507091438e-2,
    ];
    for (i, e) in expected.iter().enumerate() {
        let scale = e.abs().max(1e-3);
        assert!(
            (d[i] - e).abs() / scale < 1e-8,
            "nu_dot[{i}] = {}, expected {e}",
            d[i]
        );
    }
}

/// The tightest turn the vehicle can make: full rudder at the fins' hardware limit, at the
/// paper's 3 m/s. [`MIN_TURNING_RADIUS_M`] is this measurement rounded down, so it must lie
/// at or just below what the model turns.
#[test]
fn the_minimum_turning_radius_is_the_tightest_turn() {
    let config = PlantConfig {
        fin_limit_deg: FIN_HARDWARE_LIMIT_DEG,
        ..PlantConfig::default()
    };
    let case = Case {
        name: "rudder at the hardware limit",
        start_speed_mps: 3.0,
        demand: |_| FinDemand {
            rudder_rad: deg(FIN_HARDWARE_LIMIT_DEG),
            stern_rad: 0.0,
        },
        duration_s: TURN_STEADY_S + 35.0,
        checks: &[],
    };
    let run = simulate(config, &case);
    let radii_m = [
        run.turning_diameter_m(TURN_STEADY_S) / 2.0,
        diameter_from_rates_m(&run) / 2.0,
    ];
    println!("{}: turning radius {radii_m:?} m", case.name);
    let tightest_m = radii_m.iter().copied().fold(f64::MAX, f64::min);
    // Rounded down to the metre: at most 1 m below the measurement.
    assert!(
        (tightest_m - 1.0..=tightest_m).contains(&MIN_TURNING_RADIUS_M),
        "MIN_TURNING_RADIUS_M = {MIN_TURNING_RADIUS_M} m, measured {radii_m:?} m"
    );
}
