//! The guard: a velocity-obstacle check of the commanded direction, with a committed side per
//! obstacle and a tie broken to starboard.
//!
//! # The check
//!
//! The guard watches every track within `watch_radius_m` (beyond the avoidance onset: with the
//! tracks' velocities it sees a fast obstacle coming before the force field does). A direction
//! `u` (heading, pitch) is flown at the vehicle's speed `U`. Taking it up is not instant: a
//! turn through the angle `delta` at `turn_rate_dps` is modelled as flying on at the present
//! velocity for half the turn's time, `delta / (2 rate)`, then along `u` (the arc replaced by
//! its two tangents, which meet at its middle). Each obstacle moves at its track's constant
//! velocity. The miss distance is the least centre distance over the horizon (`horizon_s`, or
//! on the last leg the time left to its waypoint, where the run ends), the closest point of
//! approach of the two straight relative motions in closed form; its *slack* is that distance
//! less the obstacle's radius, the vehicle circle and the margin: `margin_m`, and
//! `margin_growth_mps` more per second to that closest approach (up to `margin_growth_max_m`),
//! since a straight-line forecast is worse the further it looks. `u` is safe when every
//! obstacle's slack is at least zero.
//!
//! # The choice
//!
//! When the proposed direction (the force field's) is safe and passes every committed obstacle
//! on its side with `release_margin_m` to spare, it is flown. Otherwise the guard searches
//! headings and pitches about it on a grid (`heading_step_deg`, `pitch_step_deg`) for the
//! cheapest safe candidate. The cost, in degrees: the heading change, plus `pitch_weight`
//! times the pitch change (toward the side of a steep leg the vehicle is slow to come back
//! from, above a dive, raised by the ratio of the return rates `sin(45 deg) / sin(limit -
//! |leg pitch|)`: about 4 on the paper's 35 deg dive), plus `continuity_weight` times the
//! change from the guard's own previous command (it holds its manoeuvre), plus
//! `switch_cost_deg` for a candidate more than `switch_angle_deg` from that command while an
//! obstacle is within `side_change_range_m` (close in, a switch between two different
//! manoeuvres of about the same cost is made once, not every cycle), plus
//! `reverse_weight` per degree beyond 90 deg from the leg's course (turning back is where
//! loops begin), plus `side_change_cost_deg` for passing an obstacle on the other side than
//! the one committed for it (`side_change_near_cost_deg` once it is within
//! `side_change_range_m`), plus `starboard_bias_deg` for passing an uncommitted obstacle with
//! it to starboard (a symmetric conflict goes to starboard, as the collision regulations have
//! it), plus
//! `view_weight` per degree by which an avoided, closing obstacle lies outside the sensor's
//! field of view less `view_margin_deg` (a forward-looking sonar loses what it turns from),
//! that weight raised by `view_velocity_std_weight` per m/s of the track's velocity standard
//! deviation (a young track's velocity, and the side chosen on it, firm up only while the
//! sonar keeps the obstacle in view), plus `unresolved_cost_deg` per obstacle the candidate
//! does not leave behind within the horizon (at its end still closing inside the watch
//! radius, or still within
//! `side_change_range_m`): safe over the horizon is not the same as done with, and a vehicle
//! that runs ahead of a faster crossing obstacle, or escorts one, is safe at every cycle
//! for minutes while the track waits.
//! Each obstacle the proposed direction conflicted with is committed to the side the flown
//! direction passes it on, until it recedes or leaves the watch. With no safe candidate, the
//! one with the largest slack is flown.
//!
//! The search is a coarse scan (every third grid step in each plane, fully evaluated), whose
//! cheapest safe candidate bounds a fine search of the rest of the grid in order of the cost
//! without its situation-dependent terms (a lower bound of the full cost), stopping when that
//! bound passes the best found; a fine candidate is first tested for safety alone (squared
//! distances, the first conflict ends it). With no safe coarse candidate the coarse scan's
//! largest slack is flown.

use nalgebra::Vector3;

use crate::geometry::ObstacleGeometry;
use crate::MAX_OBSTACLES;

mod costs;
mod geometry;

pub use super::GuardConfig;
use geometry::{closest2, fast_acos, wrap_once, Direction};

/// The least return angle the climb penalty assumes, rad (1 deg): a leg as steep as the pitch
/// limit leaves no room, and the penalty stays finite.
const RETURN_ROOM_FLOOR_RAD: f64 = 0.017_453_292_519_943_295;

/// The coarse scan takes every this many grid steps in each plane (15 deg with the default
/// 5 deg grid).
const COARSE_STRIDE: i32 = 3;
/// Room for the coarse scan's candidates (24 headings by 25 pitches with the defaults).
const COARSE_CANDIDATES: usize = 640;

/// The side an obstacle is passed on, seen from the vehicle at the closest approach.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Port,
    Starboard,
    /// Above or below, or dead ahead: no side.
    Neither,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Commitment {
    id: u32,
    side: Side,
}

/// What the guard looks at in one cycle.
#[derive(Debug, Clone, Copy)]
pub struct GuardInput<'a> {
    /// The vehicle's velocity, NED, m/s.
    pub velocity_mps: &'a Vector3<f64>,
    /// The obstacles it watches.
    pub obstacles: &'a [ObstacleGeometry],
    /// The vehicle circle, m.
    pub vehicle_radius_m: f64,
    /// The force field's heading and pitch, rad.
    pub proposed_heading_rad: f64,
    pub proposed_pitch_rad: f64,
    /// The pitch limit, rad.
    pub max_pitch_rad: f64,
    /// The course of the leg flown, rad (the proposed heading for a vertical leg).
    pub leg_course_rad: f64,
    /// The leg's climb angle, rad, positive up.
    pub leg_pitch_rad: f64,
    /// How long the mission may still last, s: on the last leg, the time to its waypoint at
    /// the vehicle's speed (the run ends there, so nothing after it is a conflict); infinite
    /// otherwise. The check looks no further than this or `horizon_s`.
    pub mission_left_s: f64,
}

/// What the guard decided this cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GuardDecision {
    /// Heading to fly, rad.
    pub heading_rad: f64,
    /// Pitch to fly, rad.
    pub pitch_rad: f64,
    /// The proposed direction was replaced.
    pub replaced: bool,
    /// No candidate was safe: the one with the largest slack is flown.
    pub no_safe: bool,
    /// The least slack of the flown direction over the obstacles, m (infinite with none).
    pub slack_m: f64,
}

/// The guard's state: the side committed for each obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct Guard {
    config: GuardConfig,
    commitments: Vec<Commitment>,
    /// The direction the guard flew last cycle, when it replaced the proposed one.
    last_command: Option<(f64, f64)>,
    /// The coarse scan's candidate offsets (every [`COARSE_STRIDE`]-th grid step in each
    /// plane).
    coarse: Vec<Offset>,
    /// The other candidate offsets, in order of their base cost.
    fine: Vec<Offset>,
}

/// One candidate offset from the proposed direction: grid steps in heading and pitch, the
/// cost without side terms, and the sines and cosines of the two angles (so that a
/// candidate's unit vector costs a few products, not four trigonometric calls).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Offset {
    i: i32,
    j: i32,
    base: f64,
    sin_h: f64,
    cos_h: f64,
    sin_p: f64,
    cos_p: f64,
}

/// One obstacle as the check sees it.
#[derive(Debug, Clone, Copy)]
struct Threat {
    id: u32,
    relative_position_m: Vector3<f64>,
    velocity_mps: Vector3<f64>,
    /// The obstacle's velocity relative to the vehicle's present one, m/s.
    relative_velocity_mps: Vector3<f64>,
    safe_distance_m: f64,
    /// The track's velocity standard deviation, m/s.
    velocity_std_mps: f64,
    receding: bool,
    /// True when the centre is within `side_change_range_m`.
    near: bool,
}

/// What the evaluation of every candidate of one cycle shares.
#[derive(Debug, Clone, Copy)]
struct Context {
    /// The vehicle's present direction of motion (`None` at rest).
    heading_unit: Option<Vector3<f64>>,
    speed_mps: f64,
    horizon_s: f64,
    /// The watch radius, squared, m^2.
    watch2_m2: f64,
    /// `side_change_range_m`, squared, m^2.
    near2_m2: f64,
    /// Seconds of lag per radian of turn: half the turn's time at the turn rate.
    lag_per_rad_s: f64,
}

impl Context {
    /// The straight-on time of a turn to `u`, s.
    fn lag_s(&self, u: &Vector3<f64>) -> f64 {
        let turn = self.heading_unit.map_or(0.0, |now| fast_acos(now.dot(u)));
        (turn * self.lag_per_rad_s).min(self.horizon_s)
    }
}

/// Evaluation of one candidate direction.
#[derive(Debug, Clone, Copy)]
struct Evaluation {
    /// The least of `slacks`.
    slack_m: f64,
    /// Per obstacle, in the order of the threats.
    slacks: [f64; MAX_OBSTACLES],
    sides: [Side; MAX_OBSTACLES],
    /// How many obstacles are cleared over the horizon but not left behind at its end.
    unresolved: u32,
}

impl Guard {
    /// A guard with nothing committed, for a planner whose pitch commands stay within
    /// `max_pitch_rad` both ways.
    pub fn new(config: GuardConfig, max_pitch_rad: f64) -> Guard {
        let h_steps = (180.0 / config.heading_step_deg).floor() as i32;
        // A pitch change never needs to exceed twice the limit.
        let p_steps = (2.0 * max_pitch_rad.abs().to_degrees() / config.pitch_step_deg)
            .floor()
            .min(180.0 / config.pitch_step_deg) as i32;
        let mut offsets = Vec::new();
        for i in -h_steps..=h_steps {
            // +180 and -180 are the same heading.
            if i == -h_steps && f64::from(h_steps) * config.heading_step_deg >= 180.0 {
                continue;
            }
            for j in -p_steps..=p_steps {
                let base = f64::from(i.abs()) * config.heading_step_deg
                    + config.pitch_weight * f64::from(j.abs()) * config.pitch_step_deg;
                let (sin_h, cos_h) = (f64::from(i) * config.heading_step_deg)
                    .to_radians()
                    .sin_cos();
                let (sin_p, cos_p) = (f64::from(j) * config.pitch_step_deg)
                    .to_radians()
                    .sin_cos();
                offsets.push(Offset {
                    i,
                    j,
                    base,
                    sin_h,
                    cos_h,
                    sin_p,
                    cos_p,
                });
            }
        }
        offsets.sort_by(|a, b| a.base.total_cmp(&b.base));
        let (coarse, fine) = offsets
            .into_iter()
            .partition(|o| o.i % COARSE_STRIDE == 0 && o.j % COARSE_STRIDE == 0);
        Guard {
            config,
            commitments: Vec::with_capacity(MAX_OBSTACLES),
            last_command: None,
            coarse,
            fine,
        }
    }

    /// The settings.
    pub fn config(&self) -> &GuardConfig {
        &self.config
    }

    /// Forgets every commitment.
    pub fn reset(&mut self) {
        self.commitments.clear();
        self.last_command = None;
    }

    /// True when `e` passes every committed obstacle on its side with at least the release
    /// margin.
    fn keeps_commitments(&self, threats: &[Option<Threat>], e: &Evaluation) -> bool {
        threats
            .iter()
            .flatten()
            .zip(e.sides.iter().zip(e.slacks.iter()))
            .all(|(t, (side, slack))| match self.committed(t.id) {
                None => true,
                Some(committed) => {
                    *slack >= self.config.release_margin_m
                        && (committed == Side::Neither
                            || *side == Side::Neither
                            || *side == committed)
                }
            })
    }

    fn committed(&self, id: u32) -> Option<Side> {
        self.commitments.iter().find(|c| c.id == id).map(|c| c.side)
    }

    /// The direction to fly in the situation `input`.
    pub fn decide(&mut self, input: &GuardInput<'_>) -> GuardDecision {
        let GuardInput {
            velocity_mps,
            obstacles,
            vehicle_radius_m,
            proposed_heading_rad,
            proposed_pitch_rad,
            max_pitch_rad,
            leg_course_rad,
            leg_pitch_rad,
            mission_left_s,
        } = *input;
        let climb_penalty = self.climb_penalty(leg_pitch_rad, max_pitch_rad);
        let horizon_s = self.config.horizon_s.min(mission_left_s.max(0.0));
        let speed = velocity_mps.norm();
        let mut threats = [None::<Threat>; MAX_OBSTACLES];
        for (slot, o) in threats.iter_mut().zip(obstacles) {
            *slot = Some(Threat {
                id: o.id,
                relative_position_m: o.relative_position_m,
                velocity_mps: o.relative_velocity_mps + velocity_mps,
                relative_velocity_mps: o.relative_velocity_mps,
                safe_distance_m: o.radius_m + vehicle_radius_m + self.config.margin_m,
                velocity_std_mps: o.velocity_std_mps,
                receding: o.d_rel_rate_mps > 0.0,
                near: o.relative_position_m.norm() <= self.config.side_change_range_m,
            });
        }
        let threats = &mut threats[..obstacles.len().min(MAX_OBSTACLES)];
        // The nearest to a conflict first: an unsafe candidate is then dropped sooner.
        threats.sort_by(|a, b| {
            let margin = |t: &Option<Threat>| {
                t.map_or(f64::INFINITY, |t| {
                    t.relative_position_m.norm() - t.safe_distance_m
                })
            };
            margin(a).total_cmp(&margin(b))
        });
        let threats = &*threats;
        // Commitments end when their obstacle has left the sphere or recedes.
        self.commitments.retain(|c| {
            threats
                .iter()
                .flatten()
                .any(|t| t.id == c.id && !t.receding)
        });
        let ctx = Context {
            heading_unit: velocity_mps.try_normalize(1e-9),
            speed_mps: speed,
            horizon_s,
            watch2_m2: self.config.watch_radius_m * self.config.watch_radius_m,
            near2_m2: self.config.side_change_range_m * self.config.side_change_range_m,
            lag_per_rad_s: 0.5 / self.config.turn_rate_dps.to_radians(),
        };
        let proposed = self.evaluate(
            threats,
            &ctx,
            &Direction::new(proposed_heading_rad, proposed_pitch_rad),
        );
        let needed = if self.commitments.is_empty() {
            0.0
        } else {
            self.config.release_margin_m
        };
        if proposed.slack_m >= 0.0 && self.keeps_commitments(threats, &proposed) {
            self.last_command = None;
            return GuardDecision {
                heading_rad: proposed_heading_rad,
                pitch_rad: proposed_pitch_rad,
                replaced: false,
                no_safe: false,
                slack_m: proposed.slack_m,
            };
        }
        let step_h = self.config.heading_step_deg.to_radians();
        let step_p = self.config.pitch_step_deg.to_radians();
        let limit = max_pitch_rad.abs();
        let (sin_h0, cos_h0) = proposed_heading_rad.sin_cos();
        let (sin_p0, cos_p0) = proposed_pitch_rad.sin_cos();
        let candidate = |o: &Offset| {
            let pitch = proposed_pitch_rad + f64::from(o.j) * step_p;
            (pitch.abs() <= limit + 1e-12).then(|| {
                // The angle sums from the precomputed sines and cosines.
                let (sh, ch) = (
                    sin_h0 * o.cos_h + cos_h0 * o.sin_h,
                    cos_h0 * o.cos_h - sin_h0 * o.sin_h,
                );
                let (sp, cp) = (
                    sin_p0 * o.cos_p + cos_p0 * o.sin_p,
                    cos_p0 * o.cos_p - sin_p0 * o.sin_p,
                );
                Direction {
                    heading_rad: wrap_once(proposed_heading_rad + f64::from(o.i) * step_h),
                    pitch_rad: pitch,
                    unit: Vector3::new(cp * ch, cp * sh, -sp),
                }
            })
        };
        let any_near = threats.iter().flatten().any(|t| t.near);
        let full_cost = |base: f64, e: &Evaluation, heading: f64, pitch: f64| {
            base + self.side_cost(threats, e)
                + self.config.unresolved_cost_deg * f64::from(e.unresolved)
                + self.manoeuvre_cost(heading, pitch, leg_course_rad, any_near)
                + climb_penalty(pitch - proposed_pitch_rad)
                + self.view_cost(threats, &proposed, needed, (heading, pitch))
        };
        // A coarse scan first (every `COARSE_STRIDE`-th step of the grid in each plane),
        // fully evaluated: its cheapest safe candidate bounds the fine search, and with none
        // safe its largest slack is flown.
        let mut coarse: Vec<(f64, f64, Direction)> = Vec::with_capacity(COARSE_CANDIDATES);
        for o in &self.coarse {
            let Some(d) = candidate(o) else {
                continue;
            };
            let e = self.evaluate(threats, &ctx, &d);
            coarse.push((
                e.slack_m,
                full_cost(o.base, &e, d.heading_rad, d.pitch_rad),
                d,
            ));
        }
        let mut best: Option<(f64, Direction)> = coarse
            .iter()
            .filter(|c| c.0 >= 0.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|c| (c.1, c.2));
        // The fine search over the whole grid, in order of the base cost (a lower bound of the
        // full one) up to the best cost found; an unsafe candidate is dropped at its first
        // conflict.
        if let Some(mut bound) = best.map(|b| b.0) {
            for o in &self.fine {
                if o.base >= bound {
                    break;
                }
                let Some(d) = candidate(o) else {
                    continue;
                };
                if self.is_safe(threats, &ctx, &d) {
                    let e = self.evaluate(threats, &ctx, &d);
                    let cost = full_cost(o.base, &e, d.heading_rad, d.pitch_rad);
                    if cost < bound {
                        bound = cost;
                        best = Some((cost, d));
                    }
                }
            }
        }
        // None safe: the coarse scan's largest slack, the cheapest of equals.
        let fallback = if best.is_none() {
            coarse
                .iter()
                .max_by(|a, b| a.0.total_cmp(&b.0).then(b.1.total_cmp(&a.1)))
                .map(|c| c.2)
        } else {
            None
        };
        let flown = |d: &Direction| self.evaluate(threats, &ctx, d);
        let best = best.map(|(_, d)| (d.heading_rad, d.pitch_rad, flown(&d)));
        let fallback = fallback.map(|d| (0.0, 0.0, d.heading_rad, d.pitch_rad, flown(&d)));
        let (heading, pitch, e, no_safe) = match (best, fallback) {
            (Some((h, p, e)), _) => (h, p, e, false),
            (None, Some((_, _, h, p, e))) => (h, p, e, true),
            (None, None) => (proposed_heading_rad, proposed_pitch_rad, proposed, true),
        };
        self.commit(threats, &proposed, needed, &e);
        self.last_command = Some((heading, pitch));
        GuardDecision {
            heading_rad: heading,
            pitch_rad: pitch,
            replaced: true,
            no_safe,
            slack_m: e.slack_m,
        }
    }

    /// Commits every obstacle the proposed direction conflicts with (slack below `needed`)
    /// to the side the flown direction passes it on; those already committed keep their side.
    fn commit(
        &mut self,
        threats: &[Option<Threat>],
        proposed: &Evaluation,
        needed: f64,
        flown: &Evaluation,
    ) {
        for ((t, side), slack) in threats
            .iter()
            .flatten()
            .zip(flown.sides.iter())
            .zip(proposed.slacks.iter())
        {
            if *slack >= needed || *side == Side::Neither || self.committed(t.id).is_some() {
                continue;
            }
            self.commitments.push(Commitment {
                id: t.id,
                side: *side,
            });
        }
    }
}
