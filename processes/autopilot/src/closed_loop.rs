//! Closed-loop tests: the autopilot flying the NPS AUV II plant of `auv-plant` (a
//! dev-dependency) through heading and pitch steps at a 10 Hz control rate. One table, one
//! `check` helper; the measured numbers print with `cargo test -- --nocapture`.
//!
//! Measured with the default configs (paper gains and limits, pitch-command filter on):
//!
//! | step                 | overshoot | settling (1 deg band) | error at the end |
//! |----------------------|-----------|-----------------------|------------------|
//! | heading +30 deg      | 0.04 deg  | 9.8 s                 | < 0.05 deg       |
//! | heading +90 deg      | 0.03 deg  | 15.4 s                | < 0.05 deg       |
//! | heading -90 deg      | 0.03 deg  | 15.4 s                | < 0.05 deg       |
//! | heading 170 -> -170  | 0.03 deg  | 8.8 s                 | < 0.05 deg       |
//! | pitch +5 deg         | none      | 4.0 s                 | 0.04 deg         |
//! | pitch +20 deg        | none      | 6.6 s                 | 0.17 deg         |
//! | pitch -20 deg        | none      | 6.6 s                 | 0.17 deg         |
//! | pitch -35 deg        | none      | 9.7 s                 | 0.27 deg         |
//! | heading 90, pitch -35 | 0.01 deg / none | 14.2 s / 10.8 s | < 0.01 / 0.27 deg |
//!
//! The pitch loop's small steady error is the paper's tiny `Ki` (-0.013 1/s against Kp -7: an
//! integral time of 540 s) working against the vehicle's restoring moment; it decays slowly.
//! Without the pitch-command filter the paper's stern loop overshoots a 20 deg step by 7.4 deg
//! (37 %) and rings, because its gains ask for fin rates far above 10 deg/s (the last case pins
//! that, as the reason for the filter).

use auv_plant::{FinDemand, InitialCondition, Plant, PlantConfig, VehicleState};

use crate::*;

const CONTROL_DT_S: f64 = 0.1;

/// One closed-loop step response and the bounds it must meet.
struct Case {
    name: &'static str,
    config: fn() -> AutopilotConfig,
    start_yaw_deg: f64,
    heading_cmd_deg: f64,
    pitch_cmd_deg: f64,
    duration_s: f64,
    /// Largest overshoot allowed past each command, deg: `(heading, pitch)`.
    max_overshoot_deg: (f64, f64),
    /// Latest time the error may still be outside [`SETTLE_BAND_DEG`], s: `(heading, pitch)`.
    max_settling_s: (f64, f64),
    /// Largest |error| at the end, deg: `(heading, pitch)`.
    max_final_error_deg: (f64, f64),
    /// Most sign changes of the error allowed (0 or 1: no oscillation): `(heading, pitch)`.
    max_error_sign_changes: (usize, usize),
}

/// Band of the settling time, deg.
const SETTLE_BAND_DEG: f64 = 1.0;
/// Errors smaller than this do not count as a sign change (noise floor of the count), deg.
const SIGN_CHANGE_FLOOR_DEG: f64 = 0.05;

/// What one response measured, per axis.
#[derive(Debug, Default)]
struct Axis {
    overshoot_deg: f64,
    settling_s: f64,
    final_error_deg: f64,
    sign_changes: usize,
}

fn measure(errors_deg: &[(f64, f64)], step_deg: f64) -> Axis {
    let direction = if step_deg >= 0.0 { 1.0 } else { -1.0 };
    let mut axis = Axis::default();
    let mut last_sign = 0.0;
    for &(t, e) in errors_deg {
        // Overshoot: the angle past the command, in the step's direction (error of the
        // opposite sign to the step).
        axis.overshoot_deg = axis.overshoot_deg.max(-e * direction);
        if e.abs() > SETTLE_BAND_DEG {
            axis.settling_s = t;
        }
        if e.abs() > SIGN_CHANGE_FLOOR_DEG {
            let sign = e.signum();
            if last_sign != 0.0 && sign != last_sign {
                axis.sign_changes += 1;
            }
            last_sign = sign;
        }
    }
    axis.final_error_deg = errors_deg.last().map_or(0.0, |&(_, e)| e.abs());
    axis
}

fn fly(case: &Case) -> (Axis, Axis, Vec<VehicleState>) {
    let initial = InitialCondition {
        position_m: [0.0, 0.0, 100.0],
        yaw_rad: case.start_yaw_deg.to_radians(),
        pitch_rad: 0.0,
        speed_mps: 3.0,
    };
    let mut plant = Plant::new(PlantConfig::default(), initial).unwrap();
    let mut autopilot = Autopilot::new((case.config)()).unwrap();
    let (heading_cmd, pitch_cmd) = (
        case.heading_cmd_deg.to_radians(),
        case.pitch_cmd_deg.to_radians(),
    );
    let mut heading_errors = Vec::new();
    let mut pitch_errors = Vec::new();
    let mut states = vec![*plant.state()];
    let steps = (case.duration_s / CONTROL_DT_S).round() as usize;
    for _ in 0..steps {
        let s = *plant.state();
        let input = AutopilotInput::from_body_rates(
            heading_cmd,
            pitch_cmd,
            s.euler_rad.into(),
            s.rates_body_radps.into(),
        );
        let out = autopilot.step(input, CONTROL_DT_S).unwrap();
        let demand = FinDemand {
            rudder_rad: out.rudder_cmd_rad,
            stern_rad: out.stern_cmd_rad,
        };
        plant.step(demand, CONTROL_DT_S).unwrap();
        let s = *plant.state();
        let t = s.time_s;
        heading_errors.push((t, wrap_angle_rad(heading_cmd - s.yaw_rad()).to_degrees()));
        pitch_errors.push((t, (pitch_cmd - s.pitch_rad()).to_degrees()));
        states.push(s);
    }
    let heading_step = wrap_angle_rad(heading_cmd - initial.yaw_rad).to_degrees();
    (
        measure(&heading_errors, heading_step),
        measure(&pitch_errors, case.pitch_cmd_deg),
        states,
    )
}

/// Flies every case and asserts its bounds; prints what it measured.
fn check(cases: &[Case]) {
    let mut failures = Vec::new();
    for case in cases {
        let (heading, pitch, states) = fly(case);
        println!(
            "{:<44} heading: overshoot {:6.3} deg, settled {:5.1} s, final {:6.3} deg, \
             sign changes {} | pitch: overshoot {:6.3} deg, settled {:5.1} s, final {:6.3} deg, \
             sign changes {}",
            case.name,
            heading.overshoot_deg,
            heading.settling_s,
            heading.final_error_deg,
            heading.sign_changes,
            pitch.overshoot_deg,
            pitch.settling_s,
            pitch.final_error_deg,
            pitch.sign_changes,
        );
        let mut fail = |what: &str, value: f64, bound: f64| {
            if value > bound {
                failures.push(format!("{}: {what} {value} > {bound}", case.name));
            }
        };
        fail(
            "heading overshoot",
            heading.overshoot_deg,
            case.max_overshoot_deg.0,
        );
        fail(
            "pitch overshoot",
            pitch.overshoot_deg,
            case.max_overshoot_deg.1,
        );
        fail(
            "heading settling",
            heading.settling_s,
            case.max_settling_s.0,
        );
        fail("pitch settling", pitch.settling_s, case.max_settling_s.1);
        fail(
            "heading final error",
            heading.final_error_deg,
            case.max_final_error_deg.0,
        );
        fail(
            "pitch final error",
            pitch.final_error_deg,
            case.max_final_error_deg.1,
        );
        fail(
            "heading error sign changes",
            heading.sign_changes as f64,
            case.max_error_sign_changes.0 as f64,
        );
        fail(
            "pitch error sign changes",
            pitch.sign_changes as f64,
            case.max_error_sign_changes.1 as f64,
        );
        // The fins stay within the paper's limits all along.
        let max_fin = states
            .iter()
            .map(|s| s.rudder_rad.abs().max(s.stern_rad.abs()))
            .fold(0.0, f64::max)
            .to_degrees();
        fail("largest fin angle (deg)", max_fin, 23.0 + 1e-9);
    }
    assert!(
        failures.is_empty(),
        "failed cases:\n{}",
        failures.join("\n")
    );
}

/// A case with the default config and the usual bounds: overshoot under 0.5 deg, no
/// oscillation, settled into 1 deg within `settle_s`, end error under `final_deg`.
const fn step(
    name: &'static str,
    start_yaw_deg: f64,
    heading_cmd_deg: f64,
    pitch_cmd_deg: f64,
    settle_s: (f64, f64),
    final_deg: (f64, f64),
) -> Case {
    Case {
        name,
        config: AutopilotConfig::default,
        start_yaw_deg,
        heading_cmd_deg,
        pitch_cmd_deg,
        duration_s: 40.0,
        max_overshoot_deg: (0.5, 0.5),
        max_settling_s: settle_s,
        max_final_error_deg: final_deg,
        max_error_sign_changes: (1, 1),
    }
}

#[test]
fn heading_steps_on_the_plant() {
    check(&[
        step("heading +30 deg", 0.0, 30.0, 0.0, (13.0, 0.0), (0.1, 0.1)),
        step("heading +90 deg", 0.0, 90.0, 0.0, (19.0, 0.0), (0.1, 0.1)),
        step("heading -90 deg", 0.0, -90.0, 0.0, (19.0, 0.0), (0.1, 0.1)),
        step(
            "heading 170 -> -170 deg (across the wrap)",
            170.0,
            -170.0,
            0.0,
            (11.0, 0.0),
            (0.1, 0.1),
        ),
    ]);
}

#[test]
fn pitch_steps_on_the_plant() {
    check(&[
        step("pitch +5 deg", 0.0, 0.0, 5.0, (0.0, 6.0), (0.1, 0.1)),
        step("pitch +20 deg", 0.0, 0.0, 20.0, (0.0, 9.0), (0.1, 0.3)),
        step("pitch -20 deg", 0.0, 0.0, -20.0, (0.0, 9.0), (0.1, 0.3)),
        step(
            "pitch -35 deg (the paper's track)",
            0.0,
            0.0,
            -35.0,
            (0.0, 12.0),
            (0.1, 0.4),
        ),
    ]);
}

#[test]
fn combined_step_and_the_unfiltered_pitch_loop() {
    check(&[
        step(
            "heading +90 and pitch -35 together",
            0.0,
            90.0,
            -35.0,
            (18.0, 13.0),
            (0.1, 0.4),
        ),
        Case {
            name: "pitch +20 deg, filter off (the paper's raw loop)",
            config: || AutopilotConfig {
                pitch_filter: CommandFilter {
                    enabled: false,
                    ..CommandFilter::PITCH_DEFAULT
                },
                ..AutopilotConfig::default()
            },
            start_yaw_deg: 0.0,
            heading_cmd_deg: 0.0,
            pitch_cmd_deg: 20.0,
            duration_s: 40.0,
            // Pinned as measured: 7.4 deg of overshoot and four error sign changes (ringing);
            // still stable and settling.
            max_overshoot_deg: (0.1, 8.0),
            max_settling_s: (0.0, 20.0),
            max_final_error_deg: (0.1, 0.3),
            max_error_sign_changes: (0, 4),
        },
    ]);
}

/// The paper's gain signs fit the plant's fin convention: a heading error of +30 deg gives a
/// negative rudder, which the plant turns to starboard (heading increases); a pitch error of
/// +20 deg gives a negative stern plane, which pitches the nose up.
/// What the last fin command and the vehicle must show after a signed step.
type SignCheck = fn(&AutopilotOutput, &VehicleState) -> bool;

#[test]
fn gain_signs_fit_the_fin_convention() {
    let cases: [(&str, f64, f64, SignCheck); 2] = [
        ("heading +30", 30.0, 0.0, |o, s| {
            o.rudder_cmd_rad < 0.0 && s.rates_body_radps[2] > 0.0 && s.yaw_rad() > 0.0
        }),
        ("pitch +20", 0.0, 20.0, |o, s| {
            o.stern_cmd_rad < 0.0 && s.rates_body_radps[1] > 0.0 && s.pitch_rad() > 0.0
        }),
    ];
    for (name, heading_deg, pitch_deg, ok) in cases {
        let initial = InitialCondition {
            position_m: [0.0, 0.0, 100.0],
            yaw_rad: 0.0,
            pitch_rad: 0.0,
            speed_mps: 3.0,
        };
        let mut plant = Plant::new(PlantConfig::default(), initial).unwrap();
        let mut autopilot = Autopilot::new(AutopilotConfig::default()).unwrap();
        let mut out = AutopilotOutput::default();
        // Two seconds of control: the fins have moved and the vehicle has answered.
        for _ in 0..20 {
            let s = *plant.state();
            let input = AutopilotInput::from_body_rates(
                heading_deg.to_radians(),
                pitch_deg.to_radians(),
                s.euler_rad.into(),
                s.rates_body_radps.into(),
            );
            out = autopilot.step(input, CONTROL_DT_S).unwrap();
            let demand = FinDemand {
                rudder_rad: out.rudder_cmd_rad,
                stern_rad: out.stern_cmd_rad,
            };
            plant.step(demand, CONTROL_DT_S).unwrap();
        }
        assert!(
            ok(&out, plant.state()),
            "{name}: {out:?} {:?}",
            plant.state()
        );
    }
}
