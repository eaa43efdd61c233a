//! The manoeuvre search: a [`Manoeuvre`] in the search's parameters, the evaluation of its
//! trajectory clearance, the grid and the pattern search, the onset times ([`onset_times`]) and
//! [`assess`], which returns an [`Assessment`].

use serde::{Deserialize, Serialize};

use super::config::SearchConfig;
use super::encounter::{Encounter, EncounterError, Sphere};
use super::geometry::{add, closest, heading_pitch, scale, sub, velocity, within, V3};
use crate::limits::VehicleLimits;

/// What the vehicle does from the onset (see the [module docs](super) for the model). A zero
/// duration (rate 0) is no turn.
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

    /// The grid of the [module docs](super), in a fixed order, symmetric in the sign of the
    /// turns.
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

/// Assesses `encounter` for a vehicle of `limits` with the search `search` (see the
/// [module docs](super) for the model and the search).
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
