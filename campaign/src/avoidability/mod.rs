//! Whether an obstacle encounter could be flown clear at all: [`assess`] searches the manoeuvres a
//! vehicle with given [`VehicleLimits`](crate::limits::VehicleLimits) can fly from the avoidance
//! onset and returns an [`Assessment`] (onset time, clearance without and with the best
//! [`Manoeuvre`], and whether a collision and a near miss were avoidable). An [`Encounter`] is the
//! vehicle's start and nominal direction, the obstacles ([`Sphere`]s at constant velocity) and the
//! radii; [`SearchConfig`] holds the search's resolutions. [`first_seen`] tells when the nominal
//! vehicle's sonar ([`FieldOfView`]) first sees each obstacle, [`onset_times`] when each obstacle
//! reaches the onset radius. Failures in a campaign count against the planner only when
//! [`Assessment::collision_avoidable`] (or [`Assessment::near_miss_avoidable`]) says the encounter
//! was avoidable, and that is computed here per encounter, never declared by hand.
//! [`EncounterError`] says why an input was refused. Pure and deterministic: no clock, no IO, no
//! randomness.
//!
//! # Frame and signs
//!
//! NED (x north, y east, z down), metres, seconds. Heading `psi` from north toward east
//! (a positive turn rate turns to starboard, clockwise seen from above); pitch `theta` positive
//! nose up (climbing: z decreasing). The velocity at speed `U`, heading `psi` and pitch `theta`
//! is `U (cos theta cos psi, cos theta sin psi, -sin theta)`.
//!
//! # Clearance
//!
//! The clearance to an obstacle is the distance between the vehicle's centre and the
//! obstacle's centre minus the obstacle's radius: negative is a collision (the centre inside
//! the sphere), below the vehicle radius (the paper's 20 m circle) a near miss. The clearance of
//! a trajectory is its least clearance over all obstacles and all times `t >= 0`.
//!
//! # The kinematic model
//!
//! - Until the **onset** (the first time the nominal vehicle's centre is within
//!   `onset_radius_m` of any obstacle's centre, the moment the planner starts to react) the
//!   vehicle runs straight along `direction` at `limits.speed_mps`. Its nominal heading and
//!   pitch are those of `direction`.
//! - From the onset it flies a [`Manoeuvre`]: the heading holds for `turn_delay_s`, then changes
//!   at the constant rate `turn_rate_1_radps` for `turn_duration_1_s`, then at
//!   `turn_rate_2_radps` for `turn_duration_2_s`, then holds (`|rate| <= max_turn_rate`).
//!   Independently, the pitch holds for `pitch_delay_s`, then moves toward `target_pitch_rad`
//!   (`|target| <= max_pitch_rad`) at `max_pitch_rate_radps` and holds once there. The speed
//!   never changes. This is the "delay + constant rate" model of [`crate::limits`] applied to
//!   every change of rate: by superposition (a linear view of the vehicle) a rate commanded
//!   to change at `t` changes in the model at `t + delay`, so the whole rate profile is the
//!   commanded one shifted by the delay; the transients around each change are ignored.
//! - Obstacles move at constant velocity.
//! - Not modelled: the sea surface and bottom (a climb or dive is never cut short), the
//!   vehicle's own loss of speed in a hard turn, the autopilot's tracking lag behind the pitch
//!   reference (see [`crate::limits`]).
//!
//! # Evaluation of one manoeuvre
//!
//! The trajectory is integrated from the onset on a time grid of [`SearchConfig::time_step_s`]
//! (midpoint rule on the heading and pitch profiles) until the manoeuvre is complete (both
//! angles hold); on each step the least distance between the vehicle and each obstacle is
//! taken **over the whole step** (both move linearly between the samples, and the closest
//! point of that relative segment is exact), not only at the samples. After the manoeuvre the
//! vehicle runs straight and every obstacle moves straight, so the least distance of the rest
//! of time (`t` to infinity) is the closed-form closest approach of their relative motion: there
//! is no horizon to choose and no obstacle is left approaching at the end of a window. Before
//! the onset the nominal motion is straight too, closed form again. With the 0.25 s default step
//! the chord of a full-rate turn departs from its arc by 5 mm (`U omega dt^2 / 8`); the tests
//! check that halving the step moves the best clearance by less than 0.01 m (measured: a few
//! mm at most).
//!
//! # The search
//!
//! [`Assessment::best_clearance_m`] is the largest trajectory clearance over the manoeuvres
//! searched. A manoeuvre is searched in the parameters (signed heading change `a1`, turn-rate
//! fraction `f1` of `max_turn_rate`, `a2`, `f2`, target pitch): `turn_rate = sign(a) f max_rate`,
//! `duration = |a| / (f max_rate)`.
//!
//! 1. **Grid**: `a1` and `a2` in steps of [`SearchConfig::turn_angle_step_rad`] (30 deg) up to
//!    [`SearchConfig::max_turn_angle_rad`] (180 deg) and
//!    [`SearchConfig::max_second_turn_angle_rad`] (180 deg) either way, including 0 (no turn;
//!    `a2` only after a first turn); the fractions [`SearchConfig::turn_rate_levels`] values
//!    evenly from [`SearchConfig::min_turn_rate_fraction`] to 1 (0.25 and 1); the target
//!    pitch the nominal pitch and [`SearchConfig::pitch_levels`] values evenly spaced to
//!    `max_pitch_rad` either way (+-22.5 and +-45 deg at 45 deg). 3005 manoeuvres with the
//!    defaults (a zero turn is taken once, not once per fraction). The grid contains "no
//!    manoeuvre" (no turn, nominal pitch), so the best clearance is never below the nominal
//!    one.
//! 2. **Refinement**: from each of the [`SearchConfig::refine_starts`] best grid points
//!    (4), a pattern search over the five parameters: try one step up and down in each (half
//!    the grid spacing at first, clamped to the bounds), move to the best strict improvement,
//!    halve the steps when none improves, stop after [`SearchConfig::refine_halvings`] halvings
//!    (6: to under 0.5 deg of heading change) or [`SearchConfig::refine_max_evaluations`].
//! 3. **Pruning**: a trajectory's evaluation stops as soon as its running least clearance falls
//!    below the value it has to beat (the worst of the kept grid points, the current point of
//!    the pattern search), which cuts most evaluations short.
//!
//! Everything is evaluated in a fixed order with strict comparisons, so the result is
//! deterministic, and the grid and the moves are symmetric in the sign of the turn, so a
//! mirrored encounter gets the mirrored manoeuvre and the same clearance. With three obstacles
//! one [`assess`] takes 10 to 20 ms in release on average over generated encounters (at most
//! about 35 ms; the test `assess_timing` prints it).

mod config;
mod encounter;
mod geometry;
mod search;
mod view;

pub use config::SearchConfig;
pub use encounter::{Encounter, EncounterError, Sphere};
pub use search::{assess, onset_times, Assessment, Manoeuvre};
pub use view::{first_seen, FieldOfView};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::VehicleLimits;

    /// Round numbers near the measured default plant (see `crate::limits`), without pitch:
    /// the tests' closed forms use them.
    const LIMITS: VehicleLimits = VehicleLimits {
        speed_mps: 3.0,
        max_turn_rate_radps: 0.2,
        turn_delay_s: 3.0,
        max_pitch_rad: 0.0,
        max_pitch_rate_radps: std::f64::consts::PI / 36.0,
        pitch_delay_s: 1.8,
    };

    /// [`LIMITS`] with the planner's default 45 deg of pitch.
    const LIMITS_45: VehicleLimits = VehicleLimits {
        max_pitch_rad: std::f64::consts::FRAC_PI_4,
        ..LIMITS
    };

    const DEPTH_M: f64 = 100.0;
    const ONSET_M: f64 = 150.0;
    const VEHICLE_RADIUS_M: f64 = 20.0;

    fn sphere(position_m: [f64; 3], velocity_mps: [f64; 3], radius_m: f64) -> Sphere {
        Sphere {
            position_m,
            velocity_mps,
            radius_m,
        }
    }

    /// The vehicle at (0, 0, 100) heading north, level, with `obstacles`.
    fn northward(obstacles: Vec<Sphere>) -> Encounter {
        Encounter {
            start_m: [0.0, 0.0, DEPTH_M],
            direction: [1.0, 0.0, 0.0],
            obstacles,
            onset_radius_m: ONSET_M,
            vehicle_radius_m: VEHICLE_RADIUS_M,
        }
    }

    /// `e` mirrored left/right (east to west).
    fn mirrored(e: &Encounter) -> Encounter {
        let flip = |v: [f64; 3]| [v[0], -v[1], v[2]];
        Encounter {
            start_m: flip(e.start_m),
            direction: flip(e.direction),
            obstacles: e
                .obstacles
                .iter()
                .map(|o| sphere(flip(o.position_m), flip(o.velocity_mps), o.radius_m))
                .collect(),
            ..e.clone()
        }
    }

    /// Least distance from a point `d_m` ahead of a turn's start to the full-rate circle of
    /// radius `r_m` tangent to the path there: `sqrt(d^2 + r^2) - r`.
    fn turning_circle_distance_m(d_m: f64, r_m: f64) -> f64 {
        d_m.hypot(r_m) - r_m
    }

    /// What an assessment must show; `None` fields are not checked.
    #[derive(Default)]
    struct Expect {
        /// Onset: `Some(None)` never, `Some(Some((lo, hi)))` in that range.
        onset_s: Option<Option<(f64, f64)>>,
        nominal_m: Option<(f64, f64)>,
        best_m: Option<(f64, f64)>,
        collision_avoidable: Option<bool>,
        near_miss_avoidable: Option<bool>,
    }

    struct Case {
        name: &'static str,
        encounter: Encounter,
        limits: VehicleLimits,
        expect: Expect,
    }

    /// Largest change of the best clearance when the time step is halved, m.
    const HALVED_STEP_TOLERANCE_M: f64 = 0.01;
    /// Largest difference of the best clearances of an encounter and its mirror image, m.
    const MIRROR_TOLERANCE_M: f64 = 1e-6;

    /// `a` and `b` within `tolerance` (equal infinities included).
    fn close(a: f64, b: f64, tolerance: f64) -> bool {
        a == b || (a - b).abs() <= tolerance
    }

    /// Assesses every case and checks its expectations and the invariants every assessment
    /// has: deterministic, best >= nominal, the same best clearance mirrored and (within
    /// [`HALVED_STEP_TOLERANCE_M`]) with half the time step, the verdicts consistent with the
    /// best clearance.
    fn check(cases: &[Case]) {
        let search = SearchConfig::default();
        let half_step = SearchConfig {
            time_step_s: search.time_step_s / 2.0,
            ..search
        };
        let mut failures = Vec::new();
        for case in cases {
            let mut fail = |what: String| failures.push(format!("{}: {what}", case.name));
            let Ok(a) = assess(&case.encounter, &case.limits, &search) else {
                fail("refused".into());
                continue;
            };
            println!("{}: {a:?}", case.name);
            let again = assess(&case.encounter, &case.limits, &search);
            if again.as_ref() != Ok(&a) {
                fail(format!("not deterministic: {again:?}"));
            }
            let in_range = |v: f64, (lo, hi): (f64, f64)| (lo..=hi).contains(&v);
            if let Some(onset) = case.expect.onset_s {
                let ok = match (onset, a.onset_time_s) {
                    (None, None) => true,
                    (Some(range), Some(t)) => in_range(t, range),
                    _ => false,
                };
                if !ok {
                    fail(format!("onset {:?}, expected {onset:?}", a.onset_time_s));
                }
            }
            for (what, value, range) in [
                (
                    "nominal clearance",
                    a.nominal_clearance_m,
                    case.expect.nominal_m,
                ),
                ("best clearance", a.best_clearance_m, case.expect.best_m),
            ] {
                if let Some(range) = range {
                    if !in_range(value, range) {
                        fail(format!("{what} {value} not in {range:?}"));
                    }
                }
            }
            for (what, value, expected) in [
                (
                    "collision avoidable",
                    a.collision_avoidable,
                    case.expect.collision_avoidable,
                ),
                (
                    "near miss avoidable",
                    a.near_miss_avoidable,
                    case.expect.near_miss_avoidable,
                ),
            ] {
                if expected.is_some_and(|e| e != value) {
                    fail(format!("{what} {value}, expected {expected:?}"));
                }
            }
            let earliest = onset_times(&case.encounter, &case.limits)
                .map(|times| times.into_iter().flatten().reduce(f64::min));
            if earliest != Ok(a.onset_time_s) {
                fail(format!("onset_times gives {earliest:?}"));
            }
            if a.best_clearance_m < a.nominal_clearance_m - 1e-9 {
                fail(format!(
                    "best {} below nominal {}",
                    a.best_clearance_m, a.nominal_clearance_m
                ));
            }
            if a.collision_avoidable != (a.best_clearance_m > 0.0)
                || a.near_miss_avoidable != (a.best_clearance_m > case.encounter.vehicle_radius_m)
            {
                fail("verdicts inconsistent with the best clearance".into());
            }
            match assess(&mirrored(&case.encounter), &case.limits, &search) {
                Ok(m) if close(m.best_clearance_m, a.best_clearance_m, MIRROR_TOLERANCE_M) => {}
                other => fail(format!("mirrored: {other:?}")),
            }
            match assess(&case.encounter, &case.limits, &half_step) {
                Ok(h)
                    if close(
                        h.best_clearance_m,
                        a.best_clearance_m,
                        HALVED_STEP_TOLERANCE_M,
                    ) =>
                {
                    println!(
                        "  half step: {:+.2e} m",
                        h.best_clearance_m - a.best_clearance_m
                    );
                }
                other => fail(format!("half step: {other:?}")),
            }
        }
        assert!(failures.is_empty(), "failed:\n{}", failures.join("\n"));
    }

    #[test]
    fn avoidability_of_encounters() {
        // A static obstacle dead ahead, 400 m out: onset at 150 m, (400 - 150) / 3 s. The turn
        // starts U * delay = 9 m later, 141 m short of the centre, on a circle of U / omega
        // = 15 m: the best clearance is that circle's distance minus the radius.
        let ahead = northward(vec![sphere([400.0, 0.0, DEPTH_M], [0.0; 3], 60.0)]);
        let turn_start_m = ONSET_M - LIMITS.speed_mps * LIMITS.turn_delay_s;
        let circle_m = turning_circle_distance_m(turn_start_m, LIMITS.turn_radius_m()) - 60.0;
        // A smaller obstacle already inside the onset at t = 0, 109 m ahead: the turn starts
        // 100 m short of it; radius 30.
        let near = northward(vec![sphere([109.0, 0.0, DEPTH_M], [0.0; 3], 30.0)]);
        let near_circle_m = turning_circle_distance_m(100.0, LIMITS.turn_radius_m()) - 30.0;
        let head_on = |closing_mps: f64| {
            northward(vec![sphere(
                [ONSET_M, 0.0, DEPTH_M],
                [-(closing_mps - LIMITS.speed_mps), 0.0, 0.0],
                60.0,
            )])
        };
        // Three obstacles: one crossing from starboard, one ahead to port, one overtaking.
        let three = northward(vec![
            sphere([300.0, 150.0, DEPTH_M], [0.0, -1.5, 0.0], 40.0),
            sphere([350.0, -60.0, DEPTH_M + 20.0], [0.0, 0.0, 0.0], 50.0),
            sphere([-100.0, 30.0, DEPTH_M], [4.0, 0.0, 0.0], 20.0),
        ]);
        check(&[
            Case {
                name: "static ahead, level turn only: the turning circle",
                encounter: ahead.clone(),
                limits: LIMITS,
                expect: Expect {
                    onset_s: Some(Some((83.33, 83.34))),
                    nominal_m: Some((-60.0, -60.0)),
                    best_m: Some((circle_m - 0.05, circle_m + 0.05)),
                    collision_avoidable: Some(true),
                    near_miss_avoidable: Some(true),
                },
            },
            Case {
                name: "static near ahead, level turn only: the turning circle",
                encounter: near,
                limits: LIMITS,
                expect: Expect {
                    onset_s: Some(Some((0.0, 0.0))),
                    best_m: Some((near_circle_m - 0.05, near_circle_m + 0.05)),
                    ..Expect::default()
                },
            },
            Case {
                // Pitch can only add to the turn.
                name: "static ahead with 45 deg of pitch: at least the turning circle",
                encounter: ahead,
                limits: LIMITS_45,
                expect: Expect {
                    best_m: Some((circle_m - 0.05, f64::INFINITY)),
                    near_miss_avoidable: Some(true),
                    ..Expect::default()
                },
            },
            Case {
                name: "never within the onset: nothing to avoid",
                encounter: northward(vec![
                    sphere([0.0, 400.0, DEPTH_M], [0.0; 3], 50.0),
                    sphere([0.0, -300.0, DEPTH_M], [3.0, 0.0, 0.0], 50.0),
                ]),
                limits: LIMITS_45,
                expect: Expect {
                    onset_s: Some(None),
                    nominal_m: Some((250.0, 250.0)),
                    best_m: Some((250.0, 250.0)),
                    collision_avoidable: Some(true),
                    near_miss_avoidable: Some(true),
                },
            },
            Case {
                name: "no obstacles at all",
                encounter: northward(vec![]),
                limits: LIMITS_45,
                expect: Expect {
                    onset_s: Some(None),
                    collision_avoidable: Some(true),
                    near_miss_avoidable: Some(true),
                    ..Expect::default()
                },
            },
            Case {
                // 90 m to the sphere at 20 m/s: 4.5 s, of which 3 s of delay.
                name: "head-on closing at 20 m/s from the onset: not avoidable",
                encounter: head_on(20.0),
                limits: LIMITS_45,
                expect: Expect {
                    onset_s: Some(Some((0.0, 0.0))),
                    collision_avoidable: Some(false),
                    near_miss_avoidable: Some(false),
                    ..Expect::default()
                },
            },
            Case {
                name: "head-on closing at 3.5 m/s from the onset: avoidable",
                encounter: head_on(3.5),
                limits: LIMITS,
                expect: Expect {
                    onset_s: Some(Some((0.0, 0.0))),
                    collision_avoidable: Some(true),
                    near_miss_avoidable: Some(true),
                    ..Expect::default()
                },
            },
            Case {
                name: "overlapping at t = 0: not avoidable",
                encounter: northward(vec![sphere([30.0, 10.0, DEPTH_M], [0.0; 3], 60.0)]),
                limits: LIMITS_45,
                expect: Expect {
                    onset_s: Some(Some((0.0, 0.0))),
                    best_m: Some((f64::NEG_INFINITY, 0.0)),
                    collision_avoidable: Some(false),
                    near_miss_avoidable: Some(false),
                    ..Expect::default()
                },
            },
            Case {
                name: "three obstacles, moving and static",
                encounter: three,
                limits: LIMITS_45,
                expect: Expect {
                    collision_avoidable: Some(true),
                    ..Expect::default()
                },
            },
        ]);
    }

    /// A deterministic pseudo-random number in [0, 1) (xorshift64*), for generated encounters.
    fn uniform(state: &mut u64) -> f64 {
        *state ^= *state >> 12;
        *state ^= *state << 25;
        *state ^= *state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// `count` encounters of three obstacles each around the vehicle's path (ahead at 200 to
    /// 500 m, up to 150 m to either side and 40 m up or down, 0 to 8 m/s in any horizontal
    /// direction, radius 20 to 60 m), the vehicle diving at up to 20 deg.
    fn generated(count: usize) -> Vec<Encounter> {
        let mut state = 0x9e37_79b9_7f4a_7c15;
        (0..count)
            .map(|_| {
                let mut u = || uniform(&mut state);
                let dive = 20f64.to_radians() * u();
                let obstacles = (0..3)
                    .map(|_| {
                        let along = 200.0 + 300.0 * u();
                        let across = 300.0 * (u() - 0.5);
                        let depth = DEPTH_M + along * dive.tan() + 80.0 * (u() - 0.5);
                        let course = std::f64::consts::TAU * u();
                        let speed = 8.0 * u();
                        let radius = 20.0 + 40.0 * u();
                        sphere(
                            [along, across, depth],
                            [speed * course.cos(), speed * course.sin(), 0.0],
                            radius,
                        )
                    })
                    .collect();
                Encounter {
                    direction: [dive.cos(), 0.0, dive.sin()],
                    ..northward(obstacles)
                }
            })
            .collect()
    }

    #[test]
    fn assess_timing() {
        // Timing only (printed, `cargo test --release -- --nocapture assess_timing`): the
        // measured default plant with 45 deg, three obstacles per encounter.
        let start = std::time::Instant::now();
        let limits = VehicleLimits::measure(&auv_plant::PlantConfig::default(), 45f64.to_radians())
            .expect("the default plant measures");
        let measure_s = start.elapsed().as_secs_f64();
        let search = SearchConfig::default();
        // Fewer in a debug build, where the timing means nothing.
        let encounters = generated(if cfg!(debug_assertions) { 3 } else { 20 });
        let mut times_s = Vec::new();
        let mut evaluations = 0;
        let mut avoidable = 0;
        let mut with_onset = 0;
        for e in &encounters {
            let start = std::time::Instant::now();
            let a = assess(e, &limits, &search).expect("generated encounters are valid");
            times_s.push(start.elapsed().as_secs_f64());
            evaluations += a.evaluations;
            avoidable += usize::from(a.near_miss_avoidable);
            with_onset += usize::from(a.onset_time_s.is_some());
            assert!(a.best_clearance_m >= a.nominal_clearance_m);
        }
        let total: f64 = times_s.iter().sum();
        let max = times_s.iter().copied().fold(0.0, f64::max);
        println!(
            "{} encounters of 3 obstacles ({with_onset} with an onset, {avoidable} near-miss \
             avoidable): mean {:.2} ms, max {:.2} ms per assess, {} evaluations on average; \
             measuring the limits took {:.1} ms: {limits:?}",
            encounters.len(),
            1e3 * total / encounters.len() as f64,
            1e3 * max,
            evaluations / encounters.len(),
            1e3 * measure_s,
        );
    }

    /// A `first_seen` case: its name, the encounter, `until_s`, and per obstacle `None`
    /// (never seen) or the range the first sighting must fall in.
    type SightingCase = (
        &'static str,
        Encounter,
        Option<f64>,
        Vec<Option<(f64, f64)>>,
    );

    fn check_first_seen(cases: &[SightingCase]) {
        let fov = FieldOfView::realistic_sonar();
        let search = SearchConfig::default();
        let mut failures = Vec::new();
        for (name, encounter, until_s, expected) in cases {
            let seen = first_seen(encounter, &LIMITS, &fov, *until_s, &search);
            println!("{name}: {seen:?}");
            let ok = seen.as_ref().is_ok_and(|seen| {
                seen.len() == expected.len()
                    && seen.iter().zip(expected).all(|(s, e)| match (s, e) {
                        (None, None) => true,
                        (Some(t), Some((lo, hi))) => (lo..=hi).contains(&t),
                        _ => false,
                    })
            });
            if !ok {
                failures.push(format!("{name}: {seen:?}, expected {expected:?}"));
            }
        }
        assert!(failures.is_empty(), "failed:\n{}", failures.join("\n"));
    }

    #[test]
    fn first_sightings() {
        let at = |x: f64, y: f64, z: f64, r: f64| sphere([x, y, DEPTH_M + z], [0.0; 3], r);
        let bearing_70 = 70f64.to_radians();
        // 500 m ahead, radius 10: the near surface comes within 300 m after 190 m / 3 m/s.
        let far_ahead_s = (500.0 - 10.0 - 300.0) / LIMITS.speed_mps;
        // Keeping pace 100 m ahead and closing from starboard at 5 m/s from 250 m out: inside
        // the 60 deg sector once 250 - 5 t <= 100 tan 60 deg (a point: radius 0).
        let crossing = sphere([100.0, 250.0, DEPTH_M], [LIMITS.speed_mps, -5.0, 0.0], 0.0);
        let crossing_s = (250.0 - 100.0 * 60f64.to_radians().tan()) / 5.0;
        let tolerance_s = SearchConfig::default().view_time_tolerance_s;
        let around = |t: f64| Some((t - tolerance_s, t + tolerance_s));
        // A dive of 30 deg: an obstacle level with the vehicle 200 m ahead is 30 deg above the
        // nose, out of the +-20 deg sector; one on the dive line is dead ahead.
        let dive = 30f64.to_radians();
        let diving = |obstacles| Encounter {
            direction: [dive.cos(), 0.0, dive.sin()],
            ..northward(obstacles)
        };
        check_first_seen(&[
            (
                "dead ahead in range, astern, 70 deg to the side",
                northward(vec![
                    at(200.0, 0.0, 0.0, 20.0),
                    at(-100.0, 0.0, 0.0, 20.0),
                    at(
                        200.0 * bearing_70.cos(),
                        200.0 * bearing_70.sin(),
                        0.0,
                        10.0,
                    ),
                    at(
                        200.0 * bearing_70.cos(),
                        -200.0 * bearing_70.sin(),
                        0.0,
                        10.0,
                    ),
                ]),
                None,
                vec![Some((0.0, 0.0)), None, None, None],
            ),
            (
                "far ahead: seen when its near surface is at 300 m",
                northward(vec![at(500.0, 0.0, 0.0, 10.0)]),
                None,
                vec![around(far_ahead_s)],
            ),
            (
                "far ahead, but only until 60 s",
                northward(vec![at(500.0, 0.0, 0.0, 10.0)]),
                Some(60.0),
                vec![None],
            ),
            (
                "45 deg above the nose, and the vehicle inside a sphere",
                northward(vec![at(100.0, 0.0, -100.0, 5.0), at(10.0, 0.0, 0.0, 30.0)]),
                None,
                vec![None, Some((0.0, 0.0))],
            ),
            (
                "crossing into the sector from starboard",
                northward(vec![crossing]),
                None,
                vec![around(crossing_s)],
            ),
            (
                "diving: the sector turns with the pitch",
                diving(vec![
                    at(200.0, 0.0, 0.0, 5.0),
                    at(200.0 * dive.cos(), 0.0, 200.0 * dive.sin(), 5.0),
                ]),
                None,
                vec![None, Some((0.0, 0.0))],
            ),
        ]);
    }

    /// An input that must be refused: its name, the result, and the test of the error.
    type RefusedCase = (
        &'static str,
        Result<(), EncounterError>,
        fn(&EncounterError) -> bool,
    );

    /// Inputs every function must refuse, each with the error it must give.
    fn check_refused(cases: &[RefusedCase]) {
        let mut failures = Vec::new();
        for (name, result, matches) in cases {
            if !result.as_ref().is_err_and(matches) {
                failures.push(format!("{name}: {result:?}"));
            }
        }
        assert!(failures.is_empty(), "failed:\n{}", failures.join("\n"));
    }

    #[test]
    fn refused_inputs() {
        let ok = northward(vec![sphere([300.0, 0.0, DEPTH_M], [0.0; 3], 30.0)]);
        let search = SearchConfig::default();
        let fov = FieldOfView::realistic_sonar();
        let assessed =
            |e: &Encounter, l: &VehicleLimits, s: &SearchConfig| assess(e, l, s).map(|_| ());
        fn field_is(e: &EncounterError, name: &str) -> bool {
            matches!(e, EncounterError::Invalid { field, .. } if field == name)
        }
        check_refused(&[
            (
                "zero direction",
                assessed(
                    &Encounter {
                        direction: [0.0; 3],
                        ..ok.clone()
                    },
                    &LIMITS,
                    &search,
                ),
                |e| matches!(e, EncounterError::Direction(_)),
            ),
            (
                "obstacle position NaN",
                assessed(
                    &northward(vec![sphere([0.0, f64::NAN, 0.0], [0.0; 3], 30.0)]),
                    &LIMITS,
                    &search,
                ),
                |e| {
                    matches!(e, EncounterError::Invalid { field, .. }
                        if field == "obstacles[0].position_m[1]")
                },
            ),
            (
                "negative obstacle radius",
                assessed(
                    &northward(vec![sphere([0.0; 3], [0.0; 3], -1.0)]),
                    &LIMITS,
                    &search,
                ),
                |e| field_is(e, "obstacles[0].radius_m"),
            ),
            (
                "zero onset radius",
                assessed(
                    &Encounter {
                        onset_radius_m: 0.0,
                        ..ok.clone()
                    },
                    &LIMITS,
                    &search,
                ),
                |e| field_is(e, "onset_radius_m"),
            ),
            (
                "zero speed",
                assessed(
                    &ok,
                    &VehicleLimits {
                        speed_mps: 0.0,
                        ..LIMITS
                    },
                    &search,
                ),
                |e| matches!(e, EncounterError::Limits(_)),
            ),
            (
                "zero time step",
                assessed(
                    &ok,
                    &LIMITS,
                    &SearchConfig {
                        time_step_s: 0.0,
                        ..search
                    },
                ),
                |e| field_is(e, "time_step_s"),
            ),
            (
                "rate fraction above 1",
                assessed(
                    &ok,
                    &LIMITS,
                    &SearchConfig {
                        min_turn_rate_fraction: 1.5,
                        ..search
                    },
                ),
                |e| field_is(e, "min_turn_rate_fraction"),
            ),
            (
                "field of view of zero range",
                first_seen(
                    &ok,
                    &LIMITS,
                    &FieldOfView {
                        range_m: 0.0,
                        ..fov
                    },
                    None,
                    &search,
                )
                .map(|_| ()),
                |e| field_is(e, "range_m"),
            ),
            (
                "until NaN",
                first_seen(&ok, &LIMITS, &fov, Some(f64::NAN), &search).map(|_| ()),
                |e| field_is(e, "until_s"),
            ),
        ]);
    }
}
