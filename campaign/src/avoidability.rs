//! Whether an obstacle encounter could be flown clear at all: [`assess`] searches the
//! manoeuvres a vehicle with given [`VehicleLimits`] can fly from the avoidance onset and
//! returns an [`Assessment`] (onset time, clearance without and with the best [`Manoeuvre`],
//! and whether a collision and a near miss were avoidable). An [`Encounter`] is the vehicle's
//! start and nominal direction, the obstacles ([`Sphere`]s at constant velocity) and the radii;
//! [`SearchConfig`] holds the search's resolutions. [`first_seen`] tells when the nominal
//! vehicle's sonar ([`FieldOfView`]) first sees each obstacle, [`onset_times`] when each
//! obstacle reaches the onset radius. Failures in a campaign count against the planner only
//! when [`Assessment::collision_avoidable`] (or [`Assessment::near_miss_avoidable`]) says the
//! encounter was avoidable, and that is computed here per encounter, never declared by hand.
//! [`EncounterError`] says why an input was refused. Pure and deterministic: no clock, no IO,
//! no randomness.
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

use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::limits::{LimitsError, VehicleLimits};

type V3 = [f64; 3];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(a: V3, k: f64) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// The least |a + s d| over `s` in [0, `s_max`] (`s_max` may be infinite).
fn closest(a: V3, d: V3, s_max: f64) -> f64 {
    let dd = dot(d, d);
    if dd == 0.0 {
        return norm(a);
    }
    let s = (-dot(a, d) / dd).clamp(0.0, s_max);
    norm(add(a, scale(d, s)))
}

/// Velocity of speed `speed_mps` at `heading_rad` and `pitch_rad` (NED).
fn velocity(speed_mps: f64, heading_rad: f64, pitch_rad: f64) -> V3 {
    let (sp, cp) = pitch_rad.sin_cos();
    let (sh, ch) = heading_rad.sin_cos();
    [speed_mps * cp * ch, speed_mps * cp * sh, -speed_mps * sp]
}

/// An obstacle: a sphere moving at constant velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sphere {
    /// Centre at t = 0, NED, m.
    pub position_m: [f64; 3],
    /// Constant velocity, NED, m/s.
    pub velocity_mps: [f64; 3],
    /// Radius, m; not negative.
    pub radius_m: f64,
}

impl Sphere {
    /// The centre at time `t_s`, m.
    pub fn centre_at(&self, t_s: f64) -> [f64; 3] {
        add(self.position_m, scale(self.velocity_mps, t_s))
    }
}

/// One obstacle encounter as the campaign generates it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Encounter {
    /// The vehicle's centre at t = 0, NED, m.
    pub start_m: [f64; 3],
    /// Direction of the vehicle's nominal motion (along the track) until the onset, NED; a
    /// unit vector (normalised here if it is not; refused if zero).
    pub direction: [f64; 3],
    /// The obstacles.
    pub obstacles: Vec<Sphere>,
    /// Avoidance onset, m: the centre-to-centre distance at which the planner starts to react
    /// (the planner's `avoidance_radius_m`, 150 m). Positive.
    pub onset_radius_m: f64,
    /// The vehicle's circle, m (the paper's 20 m): a clearance below it is a near miss. Not
    /// negative.
    pub vehicle_radius_m: f64,
}

/// What the vehicle does from the onset (see the module docs for the model). A zero duration
/// (rate 0) is no turn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manoeuvre {
    /// Heading rate of the first turn, rad/s, positive to starboard (heading increasing).
    pub turn_rate_1_radps: f64,
    /// Duration of the first turn, s, starting `turn_delay_s` after the onset.
    pub turn_duration_1_s: f64,
    /// Heading rate of the second turn, rad/s, right after the first.
    pub turn_rate_2_radps: f64,
    /// Duration of the second turn, s.
    pub turn_duration_2_s: f64,
    /// The pitch the vehicle moves to (after `pitch_delay_s`, at the pitch rate) and holds,
    /// rad, positive nose up.
    pub target_pitch_rad: f64,
}

/// The search's resolutions and bounds. `Default` is the documented search of the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SearchConfig {
    /// Integration and evaluation step of a manoeuvre, s. Default 0.25 s (the distance is
    /// minimised over each step, not sampled; halving it moves results by < 0.01 m, and the
    /// cost of a search is proportional to 1 / step).
    pub time_step_s: f64,
    /// Largest heading change of the first turn, either way, rad. Default pi (reversing
    /// course).
    pub max_turn_angle_rad: f64,
    /// Largest heading change of the second turn, either way, rad; 0 searches single turns
    /// only. Default pi.
    pub max_second_turn_angle_rad: f64,
    /// Spacing of the heading changes of the grid, rad. Default 30 deg.
    pub turn_angle_step_rad: f64,
    /// Slowest turn searched, as a fraction of the maximum turn rate, in (0, 1]. Default 0.25
    /// (a quarter-rate turn; slower ones only delay the avoidance).
    pub min_turn_rate_fraction: f64,
    /// Number of turn-rate fractions of the grid, evenly from `min_turn_rate_fraction` to 1
    /// (1: full rate only). Default 2.
    pub turn_rate_levels: usize,
    /// Number of target pitches of the grid on each side of level, evenly to
    /// `max_pitch_rad`, besides the nominal pitch (0: hold the nominal pitch only, in the
    /// refinement too). Default 2.
    pub pitch_levels: usize,
    /// Number of best grid points the pattern search starts from. Default 4.
    pub refine_starts: usize,
    /// The pattern search stops after this many halvings of its steps. Default 6.
    pub refine_halvings: u32,
    /// Most evaluations of one pattern search. Default 1000.
    pub refine_max_evaluations: usize,
    /// [`first_seen`] scans the relative motion of each obstacle in steps of at most this
    /// distance, m. Default 0.5 m.
    pub view_scan_step_m: f64,
    /// [`first_seen`] locates the first sighting to this time, s, by bisection. Default 1 ms.
    pub view_time_tolerance_s: f64,
}

/// Default grid spacing of the heading changes, deg.
const DEFAULT_TURN_ANGLE_STEP_DEG: f64 = 30.0;

impl Default for SearchConfig {
    fn default() -> Self {
        SearchConfig {
            time_step_s: 0.25,
            max_turn_angle_rad: std::f64::consts::PI,
            max_second_turn_angle_rad: std::f64::consts::PI,
            turn_angle_step_rad: DEFAULT_TURN_ANGLE_STEP_DEG.to_radians(),
            min_turn_rate_fraction: 0.25,
            turn_rate_levels: 2,
            pitch_levels: 2,
            refine_starts: 4,
            refine_halvings: 6,
            refine_max_evaluations: 1000,
            view_scan_step_m: 0.5,
            view_time_tolerance_s: 1e-3,
        }
    }
}

/// The sonar's field of view about the nose (`auv_sonar`'s realistic sonar: 300 m, +-60 deg,
/// +-20 deg).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldOfView {
    /// Range to the near surface of a sphere, m. Positive.
    pub range_m: f64,
    /// Half the horizontal sector, rad: azimuth from the nose in the vehicle's horizontal
    /// plane, positive to starboard. In (0, pi].
    pub half_horizontal_rad: f64,
    /// Half the vertical sector, rad: elevation above the vehicle's horizontal plane (the
    /// plane of the nose turned by the pitch). In (0, pi/2].
    pub half_vertical_rad: f64,
}

/// The result of [`assess`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Assessment {
    /// First time the nominal vehicle's centre is within `onset_radius_m` of any obstacle's
    /// centre, s; 0 when it already is at t = 0; `None` when it never is (nothing to avoid:
    /// no manoeuvre is flown and the best clearance is the nominal one).
    pub onset_time_s: Option<f64>,
    /// Trajectory clearance (least centre distance minus obstacle radius over obstacles and
    /// t >= 0) of the vehicle that never manoeuvres, m. Closed form. Infinite without
    /// obstacles.
    pub nominal_clearance_m: f64,
    /// The largest trajectory clearance over the manoeuvres searched, m.
    pub best_clearance_m: f64,
    /// A manoeuvre that achieves `best_clearance_m` (the one the search found first: the
    /// clearance is often flat in some parameters, e.g. a turn continued past the point of
    /// closest approach, so it is not unique; a first turn continued in the same direction by
    /// the second is one longer turn). Hold (no turn, nominal pitch) when there is no onset.
    pub best: Manoeuvre,
    /// `best_clearance_m > 0`: some manoeuvre keeps the vehicle's centre out of every sphere.
    pub collision_avoidable: bool,
    /// `best_clearance_m > vehicle_radius_m`: some manoeuvre keeps the vehicle's circle clear.
    pub near_miss_avoidable: bool,
    /// Number of manoeuvres evaluated (whole or cut short).
    pub evaluations: usize,
}

/// Why [`assess`] or [`first_seen`] refused its input.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EncounterError {
    #[error("`{field}` is {value}, must be {expected}")]
    Invalid {
        field: String,
        value: f64,
        expected: &'static str,
    },
    #[error("`direction` {0:?} is not a finite non-zero vector")]
    Direction([f64; 3]),
    #[error("vehicle limits refused: {0}")]
    Limits(#[from] LimitsError),
}

fn require(
    field: impl Into<String>,
    value: f64,
    ok: impl Fn(f64) -> bool,
    expected: &'static str,
) -> Result<(), EncounterError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(EncounterError::Invalid {
            field: field.into(),
            value,
            expected,
        })
    }
}

fn require_finite(field: &str, v: [f64; 3]) -> Result<(), EncounterError> {
    for (i, x) in v.iter().enumerate() {
        require(format!("{field}[{i}]"), *x, |_| true, "finite")?;
    }
    Ok(())
}

impl Encounter {
    /// `Ok` when every number is finite, the direction non-zero, the radii not negative and
    /// the onset radius positive.
    pub fn validate(&self) -> Result<(), EncounterError> {
        require_finite("start_m", self.start_m)?;
        let n = norm(self.direction);
        if !(n.is_finite() && n > 0.0) {
            return Err(EncounterError::Direction(self.direction));
        }
        require(
            "onset_radius_m",
            self.onset_radius_m,
            |v| v > 0.0,
            "positive",
        )?;
        require(
            "vehicle_radius_m",
            self.vehicle_radius_m,
            |v| v >= 0.0,
            "not negative",
        )?;
        for (i, o) in self.obstacles.iter().enumerate() {
            require_finite(&format!("obstacles[{i}].position_m"), o.position_m)?;
            require_finite(&format!("obstacles[{i}].velocity_mps"), o.velocity_mps)?;
            require(
                format!("obstacles[{i}].radius_m"),
                o.radius_m,
                |v| v >= 0.0,
                "not negative",
            )?;
        }
        Ok(())
    }

    /// The unit direction (validated non-zero).
    fn unit_direction(&self) -> V3 {
        scale(self.direction, 1.0 / norm(self.direction))
    }
}

impl SearchConfig {
    /// `Ok` when the step, the angle spacing, the scan step and tolerance are positive, the
    /// angle bounds not negative, the rate fraction in (0, 1] and there is a grid point to
    /// start from.
    pub fn validate(&self) -> Result<(), EncounterError> {
        let positive = |v: f64| v > 0.0;
        require("time_step_s", self.time_step_s, positive, "positive")?;
        require(
            "max_turn_angle_rad",
            self.max_turn_angle_rad,
            |v| v >= 0.0,
            "not negative",
        )?;
        require(
            "max_second_turn_angle_rad",
            self.max_second_turn_angle_rad,
            |v| v >= 0.0,
            "not negative",
        )?;
        require(
            "turn_angle_step_rad",
            self.turn_angle_step_rad,
            positive,
            "positive",
        )?;
        require(
            "min_turn_rate_fraction",
            self.min_turn_rate_fraction,
            |v| v > 0.0 && v <= 1.0,
            "in (0, 1]",
        )?;
        require(
            "turn_rate_levels",
            self.turn_rate_levels as f64,
            |v| v >= 1.0,
            "at least 1",
        )?;
        require(
            "refine_starts",
            self.refine_starts as f64,
            |v| v >= 1.0,
            "at least 1",
        )?;
        require(
            "view_scan_step_m",
            self.view_scan_step_m,
            positive,
            "positive",
        )?;
        require(
            "view_time_tolerance_s",
            self.view_time_tolerance_s,
            positive,
            "positive",
        )
    }
}

impl FieldOfView {
    /// The realistic sonar of `auv_sonar` (its config defaults): 300 m to the near surface,
    /// +-60 deg horizontally, +-20 deg vertically.
    pub fn realistic_sonar() -> FieldOfView {
        FieldOfView {
            range_m: 300.0,
            half_horizontal_rad: 60f64.to_radians(),
            half_vertical_rad: 20f64.to_radians(),
        }
    }

    /// `Ok` when the range is positive and the half angles in (0, pi] and (0, pi/2].
    pub fn validate(&self) -> Result<(), EncounterError> {
        require("range_m", self.range_m, |v| v > 0.0, "positive")?;
        require(
            "half_horizontal_rad",
            self.half_horizontal_rad,
            |v| v > 0.0 && v <= std::f64::consts::PI,
            "in (0, pi]",
        )?;
        require(
            "half_vertical_rad",
            self.half_vertical_rad,
            |v| v > 0.0 && v <= std::f64::consts::FRAC_PI_2,
            "in (0, pi/2]",
        )
    }

    /// Whether a sphere at `relative_m` (its centre minus the vehicle's, NED) of `radius_m` is
    /// in view of a vehicle whose nose points at `heading_rad`, `pitch_rad`: the rule of the
    /// sonar itself (`auv_sonar::FieldOfView::sees_sphere`): the near surface within range and
    /// the centre's azimuth and elevation within the sector widened by the sphere's angular
    /// radius; a vehicle inside the sphere sees it.
    fn sees(&self, to_sonar: &Rotation3<f64>, relative_m: V3, radius_m: f64) -> bool {
        let local = to_sonar * Vector3::from(relative_m);
        let range_m = local.norm();
        if range_m <= radius_m {
            return true;
        }
        let azimuth = local.y.atan2(local.x);
        let elevation = (-local.z).atan2(local.xy().norm());
        let angular_radius = (radius_m / range_m).asin();
        range_m - radius_m <= self.range_m
            && azimuth.abs() <= self.half_horizontal_rad + angular_radius
            && elevation.abs() <= self.half_vertical_rad + angular_radius
    }
}

/// Nominal heading and pitch of a unit direction.
fn heading_pitch(direction: V3) -> (f64, f64) {
    (
        direction[1].atan2(direction[0]),
        // `+ 0.0` turns the -0 of a level direction into 0.
        (-direction[2]).clamp(-1.0, 1.0).asin() + 0.0,
    )
}

/// For each obstacle, the first time the nominal vehicle (straight along `direction` at
/// `limits.speed_mps`, nose along `direction`, no roll) sees it in `fov`, s: at or after
/// t = 0 and at or before `until_s` (`None`: at any time); `None` when it never does. The
/// test of a sighting is the sonar's (see [`FieldOfView`]). The relative motion is scanned in
/// steps of at most [`SearchConfig::view_scan_step_m`] through the time its near surface is
/// within range (closed form), and the first sighting is bisected to
/// [`SearchConfig::view_time_tolerance_s`] (a sighting shorter than a scan step may be
/// missed). Pass the onset time as `until_s` for "seen before the planner reacts".
pub fn first_seen(
    encounter: &Encounter,
    limits: &VehicleLimits,
    fov: &FieldOfView,
    until_s: Option<f64>,
    search: &SearchConfig,
) -> Result<Vec<Option<f64>>, EncounterError> {
    encounter.validate()?;
    limits.validate()?;
    fov.validate()?;
    search.validate()?;
    if let Some(until) = until_s {
        require("until_s", until, |_| true, "finite")?;
    }
    let direction = encounter.unit_direction();
    let (heading, pitch) = heading_pitch(direction);
    let to_sonar = Rotation3::from_euler_angles(0.0, pitch, heading).inverse();
    let vehicle_velocity = scale(direction, limits.speed_mps);
    let until = until_s.unwrap_or(f64::INFINITY);
    Ok(encounter
        .obstacles
        .iter()
        .map(|o| {
            let r0 = sub(o.position_m, encounter.start_m);
            let dv = sub(o.velocity_mps, vehicle_velocity);
            let seen_at = |t: f64| fov.sees(&to_sonar, add(r0, scale(dv, t)), o.radius_m);
            // When the near surface is within range: |r0 + dv t| <= range + radius.
            let (t_in, t_out) = within(r0, dv, fov.range_m + o.radius_m)?;
            let (t_in, t_out) = (t_in.max(0.0), t_out.min(until));
            if t_in > t_out {
                return None;
            }
            if seen_at(t_in) {
                return Some(t_in);
            }
            let speed = norm(dv);
            if speed == 0.0 {
                return None;
            }
            let step = search.view_scan_step_m / speed;
            let mut before = t_in;
            let mut k = 1.0;
            loop {
                let t = (t_in + k * step).min(t_out);
                if seen_at(t) {
                    // Bisect between the last unseen time and the first seen one.
                    let mut after = t;
                    while after - before > search.view_time_tolerance_s {
                        let mid = 0.5 * (before + after);
                        if seen_at(mid) {
                            after = mid;
                        } else {
                            before = mid;
                        }
                    }
                    return Some(after);
                }
                if t >= t_out {
                    return None;
                }
                before = t;
                k += 1.0;
            }
        })
        .collect())
}

/// The times (t_in, t_out) of `|r0 + dv t| <= radius`, `None` when never (unbounded ends are
/// infinite).
fn within(r0: V3, dv: V3, radius: f64) -> Option<(f64, f64)> {
    let a = dot(dv, dv);
    let b = 2.0 * dot(r0, dv);
    let c = dot(r0, r0) - radius * radius;
    if a == 0.0 {
        return (c <= 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    Some(((-b - root) / (2.0 * a), (-b + root) / (2.0 * a)))
}

/// A manoeuvre in the search's parameters: signed heading changes, turn-rate fractions and the
/// target pitch.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Params([f64; 5]);

const A1: usize = 0;
const F1: usize = 1;
const A2: usize = 2;
const F2: usize = 3;
const PITCH: usize = 4;

/// Everything one encounter's evaluations share.
struct Problem<'a> {
    limits: &'a VehicleLimits,
    search: &'a SearchConfig,
    heading_rad: f64,
    pitch_rad: f64,
    /// The vehicle at the onset, m.
    onset_position_m: V3,
    /// Per obstacle: centre at the onset, velocity, radius.
    obstacles: Vec<(V3, V3, f64)>,
    /// Least clearance before the onset (closed form).
    before_onset_m: f64,
    /// Parameter bounds (low, high).
    bounds: [(f64, f64); 5],
}

/// A turn of signed heading change `angle_rad` at `fraction` of `max_rate`: (rate, duration).
fn turn(angle_rad: f64, fraction: f64, max_rate_radps: f64) -> (f64, f64) {
    if angle_rad == 0.0 {
        (0.0, 0.0)
    } else {
        let rate = fraction * max_rate_radps;
        (rate.copysign(angle_rad), angle_rad.abs() / rate)
    }
}

impl Problem<'_> {
    fn manoeuvre(&self, p: &Params) -> Manoeuvre {
        let max_rate = self.limits.max_turn_rate_radps;
        let (turn_rate_1_radps, turn_duration_1_s) = turn(p.0[A1], p.0[F1], max_rate);
        let (turn_rate_2_radps, turn_duration_2_s) = if p.0[A1] == 0.0 {
            (0.0, 0.0)
        } else {
            turn(p.0[A2], p.0[F2], max_rate)
        };
        Manoeuvre {
            turn_rate_1_radps,
            turn_duration_1_s,
            turn_rate_2_radps,
            turn_duration_2_s,
            target_pitch_rad: p.0[PITCH],
        }
    }

    /// The trajectory clearance of `p`, m; once it is certain to be below `floor` the
    /// evaluation stops and returns a value below `floor`.
    fn clearance(&self, p: &Params, floor: f64) -> f64 {
        let m = self.manoeuvre(p);
        let l = self.limits;
        let (w1, t1, w2, t2) = (
            m.turn_rate_1_radps,
            m.turn_duration_1_s,
            m.turn_rate_2_radps,
            m.turn_duration_2_s,
        );
        let heading = |tau: f64| {
            let s = tau - l.turn_delay_s;
            let change = if s <= 0.0 {
                0.0
            } else if s <= t1 {
                w1 * s
            } else if s <= t1 + t2 {
                w1 * t1 + w2 * (s - t1)
            } else {
                w1 * t1 + w2 * t2
            };
            self.heading_rad + change
        };
        let pitch_change = m.target_pitch_rad - self.pitch_rad;
        let pitch_duration = pitch_change.abs() / l.max_pitch_rate_radps;
        let pitch = |tau: f64| {
            let s = (tau - l.pitch_delay_s).clamp(0.0, pitch_duration);
            self.pitch_rad + (s * l.max_pitch_rate_radps).copysign(pitch_change)
        };
        let turn_end = if t1 + t2 > 0.0 {
            l.turn_delay_s + t1 + t2
        } else {
            0.0
        };
        let pitch_end = if pitch_change != 0.0 {
            l.pitch_delay_s + pitch_duration
        } else {
            0.0
        };
        let end = turn_end.max(pitch_end);
        let dt = self.search.time_step_s;
        let steps = (end / dt).ceil();
        let mut least = self.before_onset_m;
        let mut position = self.onset_position_m;
        let mut tau = 0.0;
        // `steps` is the manoeuvre's duration over the step: bounded by the validated limits.
        for k in 1..=(steps as u64) {
            let next = (k as f64 * dt).min(end);
            let mid = 0.5 * (tau + next);
            let v = velocity(l.speed_mps, heading(mid), pitch(mid));
            let next_position = add(position, scale(v, next - tau));
            for (centre, obstacle_v, radius) in &self.obstacles {
                let a = sub(position, add(*centre, scale(*obstacle_v, tau)));
                let b = sub(next_position, add(*centre, scale(*obstacle_v, next)));
                least = least.min(closest(a, sub(b, a), 1.0) - radius);
            }
            if least < floor {
                return least;
            }
            position = next_position;
            tau = next;
        }
        // Straight from here on, as is every obstacle: closed form to infinity.
        let v = velocity(l.speed_mps, heading(end), pitch(end));
        for (centre, obstacle_v, radius) in &self.obstacles {
            let a = sub(position, add(*centre, scale(*obstacle_v, end)));
            least = least.min(closest(a, sub(v, *obstacle_v), f64::INFINITY) - radius);
        }
        least
    }

    /// The grid of the module docs, in a fixed order, symmetric in the sign of the turns.
    fn grid(&self) -> Vec<Params> {
        let s = self.search;
        let signed_angles = |max: f64| {
            let mut angles = vec![0.0];
            // The grid count is max / step, both validated finite; at most a few hundred.
            let n = (max / s.turn_angle_step_rad + 1e-9).floor() as usize;
            for k in 1..=n {
                let a = k as f64 * s.turn_angle_step_rad;
                angles.push(a);
                angles.push(-a);
            }
            angles
        };
        let fractions: Vec<f64> = if s.turn_rate_levels == 1 {
            vec![1.0]
        } else {
            (0..s.turn_rate_levels)
                .map(|k| {
                    let x = k as f64 / (s.turn_rate_levels - 1) as f64;
                    s.min_turn_rate_fraction + x * (1.0 - s.min_turn_rate_fraction)
                })
                .rev()
                .collect()
        };
        let max_pitch = self.limits.max_pitch_rad;
        let mut pitches = vec![self.pitch_rad];
        for k in 1..=s.pitch_levels {
            let p = max_pitch * k as f64 / s.pitch_levels as f64;
            for candidate in [p, -p] {
                if !pitches.contains(&candidate) {
                    pitches.push(candidate);
                }
            }
        }
        // Every (turn angle, fraction) of turns up to `max`; with a zero turn the fraction is
        // irrelevant: one of each.
        let turns = |max: f64| -> Vec<(f64, f64)> {
            signed_angles(max)
                .into_iter()
                .flat_map(|a| {
                    let fs = if a == 0.0 {
                        &fractions[..1]
                    } else {
                        &fractions[..]
                    };
                    fs.iter().map(move |f| (a, *f))
                })
                .collect()
        };
        let first = turns(s.max_turn_angle_rad);
        let second = turns(s.max_second_turn_angle_rad);
        let mut grid = Vec::new();
        for &pitch in &pitches {
            for &(a1, f1) in &first {
                let seconds = if a1 == 0.0 { &second[..1] } else { &second[..] };
                for &(a2, f2) in seconds {
                    grid.push(Params([a1, f1, a2, f2, pitch]));
                }
            }
        }
        grid
    }

    /// The pattern search from `start` (value `value`): (best params, value, evaluations).
    fn refine(&self, start: Params, value: f64) -> (Params, f64, usize) {
        let s = self.search;
        let levels = s.turn_rate_levels.max(2) - 1;
        let pitch_levels = s.pitch_levels.max(1);
        let mut steps = [
            s.turn_angle_step_rad / 2.0,
            (1.0 - s.min_turn_rate_fraction) / levels as f64 / 2.0,
            s.turn_angle_step_rad / 2.0,
            (1.0 - s.min_turn_rate_fraction) / levels as f64 / 2.0,
            self.limits.max_pitch_rad / pitch_levels as f64 / 2.0,
        ];
        let (mut best, mut best_value) = (start, value);
        let mut evaluations = 0;
        let mut halvings = 0;
        while halvings < s.refine_halvings && evaluations < s.refine_max_evaluations {
            let mut improved: Option<(Params, f64)> = None;
            for (i, (step, (lo, hi))) in steps.iter().zip(self.bounds).enumerate() {
                for sign in [1.0, -1.0] {
                    let mut candidate = best;
                    candidate.0[i] = (best.0[i] + sign * step).clamp(lo, hi);
                    if candidate == best {
                        continue;
                    }
                    let floor = improved.map_or(best_value, |(_, v)| v);
                    let v = self.clearance(&candidate, floor);
                    evaluations += 1;
                    if v > floor {
                        improved = Some((candidate, v));
                    }
                }
            }
            match improved {
                Some((p, v)) => (best, best_value) = (p, v),
                None => {
                    halvings += 1;
                    for step in &mut steps {
                        *step /= 2.0;
                    }
                }
            }
        }
        (best, best_value, evaluations)
    }
}

/// The first time t >= 0 the nominal vehicle (moving at `vehicle_velocity`) is within the
/// onset radius of `o`'s centre, s.
fn onset_of(encounter: &Encounter, vehicle_velocity: V3, o: &Sphere) -> Option<f64> {
    let r0 = sub(encounter.start_m, o.position_m);
    let dv = sub(vehicle_velocity, o.velocity_mps);
    let (t_in, t_out) = within(r0, dv, encounter.onset_radius_m)?;
    (t_out >= 0.0).then_some(t_in.max(0.0))
}

/// Per obstacle, the first time the nominal vehicle (straight along `direction` at
/// `limits.speed_mps`) has its centre within `onset_radius_m` of the obstacle's centre, s (0
/// when it already is at t = 0; `None`: never). Closed form. [`Assessment::onset_time_s`] is
/// the earliest of them.
pub fn onset_times(
    encounter: &Encounter,
    limits: &VehicleLimits,
) -> Result<Vec<Option<f64>>, EncounterError> {
    encounter.validate()?;
    limits.validate()?;
    let vehicle_velocity = scale(encounter.unit_direction(), limits.speed_mps);
    Ok(encounter
        .obstacles
        .iter()
        .map(|o| onset_of(encounter, vehicle_velocity, o))
        .collect())
}

/// Assesses `encounter` for a vehicle of `limits` with the search `search` (see the module
/// docs for the model and the search).
pub fn assess(
    encounter: &Encounter,
    limits: &VehicleLimits,
    search: &SearchConfig,
) -> Result<Assessment, EncounterError> {
    encounter.validate()?;
    limits.validate()?;
    search.validate()?;
    let direction = encounter.unit_direction();
    let (heading_rad, pitch_rad) = heading_pitch(direction);
    let vehicle_velocity = scale(direction, limits.speed_mps);
    let relative = |o: &Sphere| {
        (
            sub(encounter.start_m, o.position_m),
            sub(vehicle_velocity, o.velocity_mps),
        )
    };
    let nominal_clearance_m = encounter
        .obstacles
        .iter()
        .map(|o| {
            let (r0, dv) = relative(o);
            closest(r0, dv, f64::INFINITY) - o.radius_m
        })
        .fold(f64::INFINITY, f64::min);
    let onset_time_s = encounter
        .obstacles
        .iter()
        .filter_map(|o| onset_of(encounter, vehicle_velocity, o))
        .reduce(f64::min);
    let hold = Manoeuvre {
        turn_rate_1_radps: 0.0,
        turn_duration_1_s: 0.0,
        turn_rate_2_radps: 0.0,
        turn_duration_2_s: 0.0,
        target_pitch_rad: pitch_rad,
    };
    let verdict = |best_clearance_m: f64, best: Manoeuvre, evaluations: usize| Assessment {
        onset_time_s,
        nominal_clearance_m,
        best_clearance_m,
        best,
        collision_avoidable: best_clearance_m > 0.0,
        near_miss_avoidable: best_clearance_m > encounter.vehicle_radius_m,
        evaluations,
    };
    let Some(onset) = onset_time_s else {
        return Ok(verdict(nominal_clearance_m, hold, 0));
    };
    let before_onset_m = encounter
        .obstacles
        .iter()
        .map(|o| {
            let (r0, dv) = relative(o);
            closest(r0, scale(dv, onset), 1.0) - o.radius_m
        })
        .fold(f64::INFINITY, f64::min);
    let max_pitch = limits.max_pitch_rad;
    let (a1_max, a2_max) = (search.max_turn_angle_rad, search.max_second_turn_angle_rad);
    let fractions = (search.min_turn_rate_fraction, 1.0);
    let problem = Problem {
        limits,
        search,
        heading_rad,
        pitch_rad,
        onset_position_m: add(encounter.start_m, scale(vehicle_velocity, onset)),
        obstacles: encounter
            .obstacles
            .iter()
            .map(|o| (o.centre_at(onset), o.velocity_mps, o.radius_m))
            .collect(),
        before_onset_m,
        bounds: [
            (-a1_max, a1_max),
            fractions,
            (-a2_max, a2_max),
            fractions,
            if search.pitch_levels == 0 {
                (pitch_rad, pitch_rad)
            } else {
                ((-max_pitch).min(pitch_rad), max_pitch.max(pitch_rad))
            },
        ],
    };

    // 1. The grid, keeping the best `refine_starts` (in grid order among equals).
    let grid = problem.grid();
    let mut evaluations = grid.len();
    let mut kept: Vec<(Params, f64)> = Vec::with_capacity(search.refine_starts + 1);
    for p in grid {
        let floor = if kept.len() == search.refine_starts {
            kept.last().map_or(f64::NEG_INFINITY, |(_, v)| *v)
        } else {
            f64::NEG_INFINITY
        };
        let v = problem.clearance(&p, floor);
        if v > floor {
            let at = kept.partition_point(|(_, kv)| *kv >= v);
            kept.insert(at, (p, v));
            kept.truncate(search.refine_starts);
        }
    }
    // 2. The pattern search from each kept point.
    let mut best: Option<(Params, f64)> = None;
    for (start, value) in kept {
        let (p, v, n) = problem.refine(start, value);
        evaluations += n;
        if best.is_none_or(|(_, bv)| v > bv) {
            best = Some((p, v));
        }
    }
    Ok(match best {
        Some((p, v)) => verdict(v, problem.manoeuvre(&p), evaluations),
        // The grid always holds "no manoeuvre", so `kept` is never empty; this is its value.
        None => verdict(nominal_clearance_m, hold, evaluations),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
