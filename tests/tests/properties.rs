//! Whatever passes `Validate` is safe to compute on: random samples of every input of the
//! sonar, planner, autopilot and plant libraries, with numbers anywhere in the finite range of
//! `f64` (extremes, subnormals, signed zeros) and counts up to capacity, are fed through each
//! process's own stage (`SonarStage`, `PlannerStage`, `AutopilotStage`, `PlantStage`: the
//! computations their processes run), for a sequence of cycles. No step may panic, and every output must be finite
//! and within its limits: the tracks the planner gets, the commands the autopilot gets, the
//! fin command the plant gets (it must pass `Validate` itself) and the vehicle state.

use auv_autopilot::{AutopilotConfig, AutopilotProcessConfig, AutopilotStage};
use auv_planner::{Algorithm, PlannerConfig, PlannerStage};
use auv_plant::{ClockMode, InitialCondition, PlantConfig, PlantProcessConfig, PlantStage};
use auv_sonar::{RealisticConfig, SonarConfig, SonarModel, SonarStage};
use ipc_types::{
    FinCommand, Guidance, Header, NavState, Obstacle, ObstacleTracks, ObstacleTruth, Track,
    Validate, MAX_OBSTACLES,
};
use proptest::prelude::*;
use proptest::test_runner::{RngSeed, TestRunner};

/// Cycles fed to one library per case: enough for filters, integrators and trackers to carry
/// state from one bad-but-valid input into the next.
const CYCLES: usize = 12;
/// The same cases every run.
const SEED: u64 = 0xa17_0b57;
const CASES: u32 = 128;

/// Any finite number: mostly of the vehicle's scale, often anywhere in `f64`'s range.
fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -500.0f64..500.0,
        1 => -4.0f64..4.0,
        1 => any::<f64>().prop_filter("finite", |v| v.is_finite()),
        1 => prop::sample::select(vec![0.0, -0.0, f64::MAX, f64::MIN, f64::MIN_POSITIVE, 1e-300]),
    ]
}

/// A number that is mostly within `max` either way (`Validate`'s bound of the field): of the
/// vehicle's scale, anywhere up to the bound, or exactly on it; sometimes any finite number
/// at all, which `Validate` refuses beyond the bound.
fn ranged(max: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => (-500.0f64..500.0).prop_map(move |v| v.clamp(-max, max)),
        3 => -max..=max,
        1 => prop::sample::select(vec![max, -max, 0.0, -0.0, f64::MIN_POSITIVE]),
        1 => finite(),
    ]
}

fn vec3() -> impl Strategy<Value = [f64; 3]> {
    let c = || ranged(ipc_types::MAX_COORDINATE_M);
    [c(), c(), c()]
}

fn velocity() -> impl Strategy<Value = [f64; 3]> {
    let v = || ranged(ipc_types::MAX_SPEED_MPS);
    [v(), v(), v()]
}

fn header() -> impl Strategy<Value = Header> {
    (any::<u64>(), finite()).prop_map(|(cycle, t)| Header::new(cycle, t))
}

fn nav_state() -> impl Strategy<Value = NavState> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let rate = || ranged(ipc_types::MAX_RATE_RADPS);
    let fin = || ranged(ipc_types::FIN_ANGLE_SANITY_LIMIT_RAD);
    (
        header(),
        (vec3(), velocity(), velocity()),
        [ranged(PI), ranged(FRAC_PI_2), ranged(PI)],
        [rate(), rate(), rate()],
        (fin(), fin(), finite()),
    )
        .prop_map(|(header, v, euler, rates, fins)| NavState {
            header,
            position_m: v.0,
            velocity_body_mps: v.1,
            velocity_ned_mps: v.2,
            euler_rad: euler,
            rates_body_radps: rates,
            rudder_rad: fins.0,
            stern_rad: fins.1,
            propeller_radps: fins.2,
        })
}

fn truth() -> impl Strategy<Value = ObstacleTruth> {
    let radius = ranged(ipc_types::MAX_COORDINATE_M);
    let obstacle = (any::<u32>(), vec3(), velocity(), radius).prop_map(|(id, p, v, r)| Obstacle {
        id,
        position_m: p,
        velocity_mps: v,
        radius_m: r.abs(),
        ..Obstacle::default()
    });
    (header(), prop::collection::vec(obstacle, 0..=MAX_OBSTACLES)).prop_map(|(header, list)| {
        let mut t = ObstacleTruth {
            header,
            count: list.len() as u32,
            ..ObstacleTruth::default()
        };
        t.obstacles[..list.len()].copy_from_slice(&list);
        t
    })
}

fn tracks() -> impl Strategy<Value = ObstacleTracks> {
    let radius = ranged(ipc_types::MAX_COORDINATE_M);
    let track = (any::<u32>(), 0u32..4, vec3(), velocity(), radius, finite()).prop_map(
        |(id, status, p, v, r, age)| Track {
            id,
            status,
            position_m: p,
            velocity_mps: v,
            radius_m: r.abs(),
            age_s: age,
            ..Track::default()
        },
    );
    (header(), prop::collection::vec(track, 0..=MAX_OBSTACLES)).prop_map(|(header, list)| {
        let mut t = ObstacleTracks {
            header,
            count: list.len() as u32,
            ..ObstacleTracks::default()
        };
        t.tracks[..list.len()].copy_from_slice(&list);
        t
    })
}

fn guidance() -> impl Strategy<Value = Guidance> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (heading, pitch) = (ranged(PI), ranged(FRAC_PI_2));
    (header(), heading, pitch, 0u32..2).prop_map(|(header, heading, pitch, status)| Guidance {
        header,
        heading_cmd_rad: heading,
        pitch_cmd_rad: pitch,
        status,
        ..Guidance::default()
    })
}

fn fin_command() -> impl Strategy<Value = FinCommand> {
    let fin = || ranged(ipc_types::FIN_ANGLE_SANITY_LIMIT_RAD);
    (header(), fin(), fin()).prop_map(|(header, rudder, stern)| FinCommand {
        header,
        rudder_cmd_rad: rudder,
        stern_cmd_rad: stern,
        ..FinCommand::default()
    })
}

/// Runs `cases` random sequences of `CYCLES` inputs through `property`; every input passed to
/// it has passed `Validate` (those that do not are dropped, as a process drops them).
fn check<T: std::fmt::Debug + Clone>(
    name: &str,
    inputs: impl Strategy<Value = T>,
    valid: fn(&T) -> bool,
    property: impl Fn(&[T]) -> Result<(), TestCaseError>,
) {
    let mut runner = TestRunner::new(ProptestConfig {
        cases: CASES,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    let sequences = prop::collection::vec(inputs, 1..=CYCLES);
    let (fed, refused) = (std::cell::Cell::new(0u32), std::cell::Cell::new(0u32));
    if let Err(e) = runner.run(&sequences, |inputs| {
        let total = inputs.len() as u32;
        let kept: Vec<T> = inputs.into_iter().filter(valid).collect();
        fed.set(fed.get() + kept.len() as u32);
        refused.set(refused.get() + total - kept.len() as u32);
        property(&kept)
    }) {
        panic!("{name}: {e}");
    }
    println!(
        "{name}: {} inputs fed, {} refused",
        fed.get(),
        refused.get()
    );
    // Both kinds must be common, or the random inputs prove little.
    assert!(
        fed.get() >= CASES && refused.get() > 0,
        "{name}: {} inputs fed, {} refused",
        fed.get(),
        refused.get()
    );
}

fn finite_all(values: impl IntoIterator<Item = f64>) -> bool {
    values.into_iter().all(f64::is_finite)
}

#[test]
fn the_sonar_reports_only_finite_tracks_within_capacity() {
    let realistic = SonarConfig {
        model: SonarModel::Realistic(RealisticConfig::default()),
    };
    for (name, config) in [("ideal", SonarConfig::default()), ("realistic", realistic)] {
        check(
            name,
            (nav_state(), truth()),
            |(n, t)| n.validate().is_ok() && t.validate().is_ok(),
            |inputs| {
                // The sonar process's own stage, as its process feeds it.
                let mut sonar = SonarStage::new(config.clone()).expect("config");
                for (nav, truth) in inputs {
                    let tracks = sonar.step(nav, truth);
                    prop_assert!(tracks.count as usize <= MAX_OBSTACLES);
                    for t in tracks.active() {
                        prop_assert!(
                            finite_all(
                                t.position_m
                                    .iter()
                                    .chain(t.velocity_mps.iter())
                                    .chain(t.covariance.iter().flatten())
                                    .copied()
                            ) && finite_all([t.radius_m, t.age_s])
                                && t.radius_m >= 0.0,
                            "{name}: {t:?}"
                        );
                    }
                    prop_assert_eq!(tracks.validate(), Ok(()), "{}: {:?}", name, tracks);
                }
                Ok(())
            },
        );
    }
}

#[test]
fn the_planner_commands_only_finite_headings_and_pitches_within_its_limit() {
    let mvff = PlannerConfig {
        algorithm: Algorithm::Mvff(Box::default()),
        ..PlannerConfig::default()
    };
    for (name, config) in [("vff", PlannerConfig::default()), ("mvff", mvff)] {
        let limit = config.max_pitch_cmd_rad();
        check(
            name,
            (nav_state(), tracks()),
            |(n, t)| n.validate().is_ok() && t.validate().is_ok(),
            |inputs| {
                // The planner process's own stage, as its process feeds it.
                let mut planner = PlannerStage::new(config.clone()).expect("config");
                for (nav, tracks) in inputs {
                    let g = planner.step(nav, tracks);
                    prop_assert!(
                        finite_all([g.heading_cmd_rad, g.pitch_cmd_rad])
                            && g.pitch_cmd_rad.abs() <= limit + 1e-12,
                        "{name}: heading {} pitch {}",
                        g.heading_cmd_rad,
                        g.pitch_cmd_rad
                    );
                    let count = (g.obstacle_count as usize).min(MAX_OBSTACLES);
                    prop_assert!(
                        finite_all(
                            g.resultant
                                .iter()
                                .chain(g.force_attract.iter())
                                .chain(g.force_track.iter())
                                .chain(g.force_repulse.iter())
                                .chain(g.alpha.iter())
                                .chain(g.beta.iter())
                                .chain(g.gamma_horizontal[..count].iter())
                                .chain(g.gamma_vertical[..count].iter())
                                .copied()
                        ) && finite_all([g.cross_track_m, g.distance_to_waypoint_m]),
                        "{name}: {g:?}"
                    );
                    prop_assert_eq!(g.validate(), Ok(()), "{}: {:?}", name, g);
                }
                Ok(())
            },
        );
    }
}

#[test]
fn the_autopilot_commands_only_finite_fins_within_their_limits() {
    let config = AutopilotConfig::default();
    let rudder_limit = config.rudder.output_limit_deg.to_radians();
    let stern_limit = config.stern.output_limit_deg.to_radians();
    let period_s = 0.05;
    check(
        "autopilot",
        (nav_state(), guidance()),
        |(n, g)| n.validate().is_ok() && g.validate().is_ok(),
        |inputs| {
            // The autopilot process's own stage, as its process feeds it.
            let mut autopilot = AutopilotStage::new(AutopilotProcessConfig {
                control_period_s: period_s,
                autopilot: config.clone(),
            })
            .expect("config");
            for (nav, guidance) in inputs {
                // A refused step holds the last command, which was checked already.
                let (command, _) = autopilot.step(nav, guidance);
                prop_assert!(
                    command.rudder_cmd_rad.abs() <= rudder_limit + 1e-12
                        && command.stern_cmd_rad.abs() <= stern_limit + 1e-12,
                    "{command:?}"
                );
                prop_assert_eq!(command.validate(), Ok(()), "{:?}", command);
            }
            Ok(())
        },
    );
}

#[test]
fn the_plant_keeps_a_finite_state_and_its_fins_within_the_limit() {
    let config = PlantConfig::default();
    let limit = config.fin_limit_deg.to_radians();
    let process = PlantProcessConfig {
        control_period_s: 0.05,
        time_limit_s: 3600.0,
        initial: InitialCondition {
            position_m: [0.0, 0.0, 30.0],
            yaw_rad: 0.0,
            pitch_rad: 0.0,
            speed_mps: config.surge_speed_mps,
        },
        plant: config,
        obstacles: Vec::new(),
        clock: ClockMode::Lockstep,
        fin_deadline_s: 0.05,
        fin_hold_timeout_s: 0.5,
        resume: None,
    };
    check(
        "plant",
        fin_command(),
        |f| f.validate().is_ok(),
        |inputs| {
            // The plant process's own stage: the fin hold, the end of the run and the step.
            let mut plant = PlantStage::new(&process).expect("config");
            for (k, fin) in (0..).zip(inputs) {
                plant.advance(k, Some(fin)).map_err(|e| {
                    TestCaseError::fail(format!("step refused a valid command: {e}"))
                })?;
                let s = plant.nav(k + 1);
                prop_assert!(
                    finite_all(
                        s.position_m
                            .iter()
                            .chain(s.euler_rad.iter())
                            .chain(s.velocity_body_mps.iter())
                            .chain(s.rates_body_radps.iter())
                            .copied()
                    ) && finite_all([s.header.sim_time_s, s.propeller_radps]),
                    "{s:?}"
                );
                prop_assert!(
                    s.rudder_rad.abs() <= limit + 1e-12 && s.stern_rad.abs() <= limit + 1e-12,
                    "{s:?}"
                );
            }
            Ok(())
        },
    );
}
