//! Unit tests of the PID loop, the command filter, the autopilot's input handling and its
//! configuration. Each table is run by one `check...` helper that names the failing case.

use std::f64::consts::PI;

use crate::*;

const DT_S: f64 = 0.1;

fn deg(d: f64) -> f64 {
    d.to_radians()
}

// ------------------------------------------------------------------ PID

/// A test loop: the paper's stern limits (23 deg, 10 deg/s) with chosen gains.
fn loop_config(kp: f64, kd_s: f64, ki_per_s: f64) -> LoopConfig {
    LoopConfig {
        kp,
        kd_s,
        ki_per_s,
        ..LoopConfig::PAPER_STERN
    }
}

/// A PID case: a loop, a sequence of `(error rad, rate rad/s)` updates at `DT_S`, and a check on
/// the terms of every update that returns `Err(reason)` on failure.
struct PidCase {
    name: &'static str,
    config: LoopConfig,
    inputs: fn(usize) -> (f64, f64),
    updates: usize,
    check: fn(&[PidTerms]) -> Result<(), String>,
}

fn check_pid(cases: &[PidCase]) {
    let mut failures = Vec::new();
    for case in cases {
        let mut pid = Pid::new(case.config);
        let terms: Vec<PidTerms> = (0..case.updates)
            .map(|i| {
                let (error, rate) = (case.inputs)(i);
                pid.update(error, rate, DT_S)
            })
            .collect();
        if let Err(reason) = (case.check)(&terms) {
            failures.push(format!("{}: {reason}", case.name));
        }
    }
    assert!(
        failures.is_empty(),
        "failed cases:\n{}",
        failures.join("\n")
    );
}

fn ensure(ok: bool, reason: impl FnOnce() -> String) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(reason())
    }
}

const LIMIT_RAD: f64 = 23.0 * PI / 180.0;
const RATE_STEP_RAD: f64 = 10.0 * PI / 180.0 * DT_S;
const TOL: f64 = 1e-12;

#[test]
fn pid_loop() {
    check_pid(&[
        PidCase {
            name: "proportional only, small error: output = kp e after the slew",
            config: loop_config(-7.0, 0.0, 0.0),
            inputs: |_| (deg(1.0), 0.0),
            updates: 20,
            check: |t| {
                let last = t[t.len() - 1].output;
                ensure((last - -7.0 * deg(1.0)).abs() < TOL, || {
                    format!("output {last}")
                })
            },
        },
        PidCase {
            name: "saturation: a huge error never commands more than 23 deg",
            config: loop_config(-7.0, -4.3, -0.013),
            inputs: |_| (deg(90.0), 0.0),
            updates: 100,
            check: |t| {
                let max = t.iter().map(|x| x.output.abs()).fold(0.0, f64::max);
                let last = t[t.len() - 1].output;
                ensure(max <= LIMIT_RAD + TOL, || format!("max {max}"))?;
                ensure((last + LIMIT_RAD).abs() < TOL, || format!("last {last}"))
            },
        },
        PidCase {
            name: "rate limit: no update moves the output more than 10 deg/s * dt",
            config: loop_config(-7.0, -4.3, 0.0),
            // A bang-bang error and a jumping rate.
            inputs: |i| {
                let s = if (i / 7) % 2 == 0 { 1.0 } else { -1.0 };
                (s * deg(30.0), -s * 0.3)
            },
            updates: 60,
            check: |t| {
                let mut prev = 0.0;
                for x in t {
                    let change = (x.output - prev).abs();
                    ensure(change <= RATE_STEP_RAD + TOL, || format!("change {change}"))?;
                    prev = x.output;
                }
                Ok(())
            },
        },
        PidCase {
            name: "rate limit: from 0 to the limit takes 2.3 s at 10 deg/s",
            config: loop_config(-7.0, 0.0, 0.0),
            inputs: |_| (deg(90.0), 0.0),
            updates: 30,
            check: |t| {
                let at_1s = t[9].output;
                ensure((at_1s + 10.0 * RATE_STEP_RAD).abs() < 1e-9, || {
                    format!("{at_1s}")
                })?;
                let first = t.iter().position(|x| (x.output + LIMIT_RAD).abs() < TOL);
                ensure(first == Some(22), || {
                    format!("limit first reached at {first:?}")
                })
            },
        },
        PidCase {
            name: "derivative on the measured rate: a command step gives no kick",
            config: loop_config(-7.0, -4.3, 0.0),
            // The error steps from 0 to 0.5 deg at update 5; the vehicle is not moving.
            inputs: |i| (if i < 5 { 0.0 } else { deg(0.5) }, 0.0),
            updates: 6,
            check: |t| {
                let d = t[5].derivative;
                ensure(d == 0.0, || {
                    format!("derivative term {d} on a command step")
                })?;
                let u = t[5].unlimited;
                ensure((u - -7.0 * deg(0.5)).abs() < TOL, || {
                    format!("unlimited {u}")
                })
            },
        },
        PidCase {
            name: "derivative term is -kd * rate",
            config: loop_config(-7.0, -4.3, 0.0),
            inputs: |_| (0.0, 0.01),
            updates: 1,
            check: |t| {
                let d = t[0].derivative;
                ensure((d - 0.043).abs() < TOL, || format!("derivative {d}"))
            },
        },
        PidCase {
            name: "integral accumulates ki e dt while unsaturated",
            config: loop_config(-1.0, 0.0, -0.1),
            inputs: |_| (deg(0.1), 0.0),
            updates: 50,
            check: |t| {
                let i = t[t.len() - 1].integral;
                let expect = -0.1 * deg(0.1) * DT_S * 50.0;
                ensure((i - expect).abs() < 1e-12, || {
                    format!("integral {i}, expected {expect}")
                })?;
                ensure(t.iter().all(|x| !x.integral_held), || "held".into())
            },
        },
        PidCase {
            name: "anti-windup: the integral is held while saturated",
            config: loop_config(-7.0, 0.0, -0.5),
            inputs: |_| (deg(60.0), 0.0),
            updates: 200,
            check: |t| {
                // Saturated (or slewing) from the first update: the integral never moves.
                let i = t[t.len() - 1].integral;
                ensure(i == 0.0, || format!("integral wound up to {i}"))?;
                ensure(t.iter().all(|x| x.integral_held), || "not held".into())
            },
        },
        PidCase {
            name: "anti-windup: leaves saturation as soon as the error reverses",
            config: loop_config(-7.0, 0.0, -0.5),
            // 20 s of a saturating error, then a small opposite error.
            inputs: |i| (if i < 200 { deg(60.0) } else { deg(-1.0) }, 0.0),
            updates: 240,
            check: |t| {
                // Without anti-windup the integral would hold -0.5 * 60 deg * 20 s of fin; with
                // it the output heads for +7 deg at the slew rate at once.
                let after = &t[200..];
                ensure(after[0].output > t[199].output, || {
                    "did not turn back".into()
                })?;
                let settled = after[after.len() - 1].output;
                ensure(settled > deg(6.0), || format!("output {settled}"))
            },
        },
        PidCase {
            name: "anti-windup: integrates inward while saturated",
            config: loop_config(-7.0, -4.3, -0.5),
            // A fast pitch-up rate saturates the output positive through the derivative term
            // while a small positive error's integral pulls the other way, back inside.
            inputs: |_| (deg(1.0), 0.5),
            updates: 50,
            check: |t| {
                let x = t[t.len() - 1];
                ensure((x.output - LIMIT_RAD).abs() < TOL, || {
                    format!("not saturated {x:?}")
                })?;
                ensure(!x.integral_held && x.integral < 0.0, || format!("{x:?}"))
            },
        },
        PidCase {
            name: "the integral is clamped at the output limit",
            config: loop_config(-0.001, 0.0, -1.0),
            inputs: |_| (deg(10.0), 0.0),
            updates: 200,
            check: |t| {
                let i = t[t.len() - 1].integral;
                ensure(i >= -LIMIT_RAD - TOL, || format!("integral {i}"))
            },
        },
    ]);
}

#[test]
fn pid_reset() {
    let mut pid = Pid::new(LoopConfig::PAPER_RUDDER);
    for _ in 0..10 {
        pid.update(deg(5.0), 0.0, DT_S);
    }
    assert!(pid.output_rad() != 0.0 && pid.integral_rad() != 0.0);
    pid.reset();
    assert_eq!((pid.output_rad(), pid.integral_rad()), (0.0, 0.0));
}

// ------------------------------------------------------------------ autopilot input

fn input(heading_cmd_deg: f64, yaw_deg: f64) -> AutopilotInput {
    AutopilotInput {
        heading_cmd_rad: deg(heading_cmd_deg),
        yaw_rad: deg(yaw_deg),
        ..AutopilotInput::default()
    }
}

/// What one output must show.
type OutputCheck = fn(&AutopilotOutput) -> bool;

/// One autopilot update from rest and what its output must show.
fn check_first_update(cases: &[(&str, AutopilotInput, OutputCheck)]) {
    for (name, input, ok) in cases {
        let mut autopilot = Autopilot::new(AutopilotConfig::default()).unwrap();
        let out = autopilot.step(*input, DT_S).unwrap();
        assert!(ok(&out), "{name}: {out:?}");
    }
}

#[test]
fn heading_error_is_wrapped_and_signed() {
    check_first_update(&[
        (
            "cmd 30, yaw 0: error +30 deg, rudder negative (turn to starboard)",
            input(30.0, 0.0),
            |o| (o.heading_error_rad - deg(30.0)).abs() < 1e-12 && o.rudder_cmd_rad < 0.0,
        ),
        (
            "cmd -170, yaw 170: error +20 deg across the wrap, not -340",
            input(-170.0, 170.0),
            |o| (o.heading_error_rad - deg(20.0)).abs() < 1e-9 && o.rudder_cmd_rad < 0.0,
        ),
        (
            "cmd 170, yaw -170: error -20 deg across the wrap",
            input(170.0, -170.0),
            |o| (o.heading_error_rad + deg(20.0)).abs() < 1e-9 && o.rudder_cmd_rad > 0.0,
        ),
        (
            "cmd 180, yaw 0: error +180 (the (-pi, pi] convention)",
            input(180.0, 0.0),
            |o| (o.heading_error_rad - PI).abs() < 1e-12,
        ),
        ("cmd 720 + 10, yaw 0: error +10", input(730.0, 0.0), |o| {
            (o.heading_error_rad - deg(10.0)).abs() < 1e-9
        }),
        (
            "pitch cmd +10 (nose up): stern negative",
            AutopilotInput {
                pitch_cmd_rad: deg(10.0),
                ..AutopilotInput::default()
            },
            |o| o.stern_cmd_rad < 0.0 && o.rudder_cmd_rad == 0.0,
        ),
        (
            "first update slews at most 10 deg/s * dt",
            AutopilotInput {
                pitch_cmd_rad: deg(-30.0),
                heading_cmd_rad: deg(-90.0),
                ..AutopilotInput::default()
            },
            |o| {
                o.stern_cmd_rad.abs() <= RATE_STEP_RAD + TOL
                    && o.rudder_cmd_rad.abs() <= RATE_STEP_RAD + TOL
            },
        ),
    ]);
}

#[test]
fn euler_rates_from_body_rates() {
    /// Euler angles (deg), body rates, expected (pitch rate, yaw rate).
    type RateCase = ([f64; 3], [f64; 3], (f64, f64));
    let cases: [RateCase; 3] = [
        ([0.0, 0.0, 1.0], [0.0, 0.02, 0.1], (0.02, 0.1)),
        // Pitched 60 deg, no roll: psi_dot = r / cos(theta) = 2 r.
        ([0.0, 60.0, 0.0], [0.0, 0.0, 0.1], (0.0, 0.2)),
        // Rolled 90 deg: a body yaw rate is a pitch rate of -r.
        ([90.0, 0.0, 0.0], [0.0, 0.0, 0.1], (-0.1, 0.0)),
    ];
    for (euler_deg, rates, (pitch_rate, yaw_rate)) in cases {
        let euler = euler_deg.map(deg);
        let i = AutopilotInput::from_body_rates(0.1, 0.2, euler, rates);
        assert!(
            (i.pitch_rate_radps - pitch_rate).abs() < 1e-12,
            "{euler_deg:?}: {i:?}"
        );
        assert!(
            (i.yaw_rate_radps - yaw_rate).abs() < 1e-12,
            "{euler_deg:?}: {i:?}"
        );
        assert_eq!((i.heading_cmd_rad, i.pitch_cmd_rad), (0.1, 0.2));
        assert_eq!((i.pitch_rad, i.yaw_rad), (euler[1], euler[2]));
    }
}

#[test]
fn step_errors_leave_the_loops_alone() {
    let bad: [(&str, AutopilotInput, f64, &str); 5] = [
        ("dt zero", input(10.0, 0.0), 0.0, "step length 0 s"),
        ("dt negative", input(10.0, 0.0), -0.1, "step length -0.1 s"),
        ("dt NaN", input(10.0, 0.0), f64::NAN, "step length NaN s"),
        ("dt 11 s", input(10.0, 0.0), 11.0, "at most 10 s"),
        (
            "NaN yaw rate",
            AutopilotInput {
                yaw_rate_radps: f64::NAN,
                ..input(10.0, 0.0)
            },
            DT_S,
            "`yaw_rate_radps` is NaN",
        ),
    ];
    for (name, input, dt, text) in bad {
        let mut autopilot = Autopilot::new(AutopilotConfig::default()).unwrap();
        autopilot.step(self::input(5.0, 0.0), DT_S).unwrap();
        let before = autopilot.clone();
        let message = autopilot.step(input, dt).unwrap_err().to_string();
        assert!(message.contains(text), "{name}: {message}");
        assert_eq!(autopilot, before, "{name}: state changed");
    }
}

// ------------------------------------------------------------------ command filter

#[test]
fn command_filter() {
    // (name, wrapping, command, start, check on the reference trajectory)
    type Check = fn(&[f64]) -> Result<(), String>;
    let cases: [(&str, bool, f64, f64, Check); 4] = [
        (
            "pitch step -35 deg: reaches it, no overshoot",
            false,
            deg(-35.0),
            0.0,
            |r| {
                let last = r[r.len() - 1];
                ensure((last - deg(-35.0)).abs() < deg(0.01), || {
                    format!("last {last}")
                })?;
                let min = r.iter().copied().fold(0.0, f64::min);
                ensure(min >= deg(-35.0) - 1e-9, || format!("overshoot to {min}"))
            },
        ),
        (
            "pitch step -35 deg: rate never above 5 deg/s",
            false,
            deg(-35.0),
            0.0,
            |r| {
                let max = r
                    .windows(2)
                    .map(|w| (w[1] - w[0]).abs() / DT_S)
                    .fold(0.0, f64::max);
                ensure(max <= deg(5.0) + 1e-9, || format!("rate {max}"))
            },
        ),
        (
            "heading 170 -> -170: the short way, through 180",
            true,
            deg(-170.0),
            deg(170.0),
            |r| {
                // Moves up from 170, wraps to -180.., ends at -170.
                ensure(r[1] > deg(170.0), || format!("went the long way: {}", r[1]))?;
                let last = r[r.len() - 1];
                ensure((last - deg(-170.0)).abs() < deg(0.01), || {
                    format!("last {last}")
                })?;
                ensure(r.iter().all(|a| a.abs() >= deg(169.999)), || {
                    "left the short arc".into()
                })
            },
        ),
        (
            "starts from the measurement, not from 0",
            false,
            deg(10.0),
            deg(8.0),
            |r| {
                ensure((r[0] - deg(8.0)).abs() < deg(0.1), || {
                    format!("first {}", r[0])
                })
            },
        ),
    ];
    for (name, wrapping, command, start, check) in cases {
        let mut filter = ReferenceFilter::new(CommandFilter::PITCH_DEFAULT, wrapping);
        let r: Vec<f64> = (0..300)
            .map(|_| filter.update(command, start, 0.0, DT_S))
            .collect();
        if let Err(reason) = check(&r) {
            panic!("{name}: {reason}");
        }
    }
    let mut off = ReferenceFilter::new(CommandFilter::HEADING_DEFAULT, true);
    assert_eq!(
        off.update(1.0, 0.0, 0.0, DT_S),
        1.0,
        "disabled: the raw command"
    );
}

// ------------------------------------------------------------------ configuration

type Mutation = fn(&mut AutopilotConfig);

/// Builds an autopilot from the default config after `mutate`; asserts it is refused with a
/// message containing `expect`, or accepted when `expect` is `None`.
fn check_config(cases: &[(&str, Mutation, Option<&str>)]) {
    let mut failures = Vec::new();
    for (name, mutate, expect) in cases {
        let mut config = AutopilotConfig::default();
        mutate(&mut config);
        let got = Autopilot::new(config)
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
    check_config(&[
        ("default (the paper's)", |_| {}, None),
        (
            "NaN rudder kp",
            |c| c.rudder.kp = f64::NAN,
            Some("`rudder.kp` is NaN, not a finite"),
        ),
        (
            "infinite stern kd",
            |c| c.stern.kd_s = f64::NEG_INFINITY,
            Some("`stern.kd_s` is -inf"),
        ),
        (
            "positive rudder kp (wrong sign for the NPS fins)",
            |c| c.rudder.kp = 1.3,
            Some("`rudder.kp` is 1.3, must be negative"),
        ),
        (
            "zero stern kp",
            |c| c.stern.kp = 0.0,
            Some("`stern.kp` is 0, must be negative"),
        ),
        (
            "positive stern ki",
            |c| c.stern.ki_per_s = 0.013,
            Some("`stern.ki_per_s` is 0.013, must be zero or negative"),
        ),
        ("zero ki accepted (PD)", |c| c.rudder.ki_per_s = 0.0, None),
        (
            "zero rate limit",
            |c| c.rudder.rate_limit_dps = 0.0,
            Some("`rudder.rate_limit_dps` is 0, must be positive"),
        ),
        (
            "negative output limit",
            |c| c.stern.output_limit_deg = -23.0,
            Some("`stern.output_limit_deg` is -23, must be positive"),
        ),
        (
            "output limit 40 deg beyond hardware",
            |c| c.stern.output_limit_deg = 40.0,
            Some("40 deg, beyond the 30 deg"),
        ),
        (
            "zero filter frequency",
            |c| c.pitch_filter.natural_frequency_radps = 0.0,
            Some("`pitch_filter.natural_frequency_radps` is 0"),
        ),
        (
            "NaN heading filter rate (checked even when disabled)",
            |c| c.heading_filter.rate_limit_dps = f64::NAN,
            Some("`heading_filter.rate_limit_dps` is NaN"),
        ),
    ]);
}

#[test]
fn config_defaults_are_the_papers() {
    let c = AutopilotConfig::default();
    assert_eq!(
        (c.rudder.kp, c.rudder.kd_s, c.rudder.ki_per_s),
        (-1.3, -2.7, -0.0001)
    );
    assert_eq!(
        (c.stern.kp, c.stern.kd_s, c.stern.ki_per_s),
        (-7.0, -4.3, -0.013)
    );
    for l in [c.rudder, c.stern] {
        assert_eq!((l.output_limit_deg, l.rate_limit_dps), (23.0, 10.0));
    }
}

#[test]
fn config_serde() {
    let text = toml::to_string(&AutopilotConfig::default()).unwrap();
    let back: AutopilotConfig = toml::from_str(&text).unwrap();
    assert_eq!(back, AutopilotConfig::default());
    let partial: AutopilotConfig = toml::from_str(
        "[pitch_filter]\nenabled = false\nnatural_frequency_radps = 1.0\nrate_limit_dps = 5.0\n",
    )
    .unwrap();
    assert!(!partial.pitch_filter.enabled);
    assert_eq!(partial.stern, LoopConfig::PAPER_STERN);
    let unknown = toml::from_str::<AutopilotConfig>("[rudder]\nkp = -1.0\ngain = 2.0\n");
    assert!(unknown.is_err());
    let json = serde_json::to_string(&AutopilotConfig::default()).unwrap();
    assert_eq!(
        serde_json::from_str::<AutopilotConfig>(&json).unwrap(),
        AutopilotConfig::default()
    );
}
