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
use serde::{Deserialize, Serialize};

use super::check;
use crate::config::PlannerConfigError;
use crate::geometry::ObstacleGeometry;
use crate::MAX_OBSTACLES;

/// `[planner.extensions.guard]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuardConfig {
    /// On or off; left out: as the profile says.
    pub enabled: Option<bool>,
    /// Clearance kept beyond the vehicle circle meeting a sphere, m, for a closest approach
    /// now; `margin_growth_mps` adds to it for one further ahead. Default 10 m.
    pub margin_m: f64,
    /// With the guard on, the force field's repulsion `sum F_ri` is scaled by this before it
    /// joins the resultant. Default 0.125: the paper's gamma gains (4 horizontally, 5.5
    /// vertically) tuned alone to keep the vehicle clear, and at full strength they fight the
    /// guard (the command swings between the two, the vehicle weaves and circles); an eighth
    /// of them (0.5 and 0.69) still opens the approach early, which leaves the guard smaller
    /// turns. 1 keeps the paper's repulsion.
    pub repulsion_scale: f64,
    /// The guard watches every tracked obstacle whose centre is within this of the vehicle's,
    /// m, not only those inside the avoidance onset: with the tracks' velocities it sees a
    /// fast obstacle coming before the force field does. Default 300 m, the sensors' range.
    /// At most the onset means the onset.
    pub watch_radius_m: f64,
    /// Look-ahead of the check, s. Default 120 s: two 60 m spheres closing head-on at 8 m/s
    /// (a 5 m/s obstacle against the 3 m/s vehicle) are 960 m apart 120 s before they meet,
    /// beyond any avoidance onset.
    pub horizon_s: f64,
    /// The vehicle's turn rate while taking up a new direction, deg/s. Default 6 deg/s: the
    /// autopilot turns the NPS AUV II through 90 deg in about 15 s (its closed-loop tests).
    pub turn_rate_dps: f64,
    /// Grid of the candidate headings, deg. Default 5.
    pub heading_step_deg: f64,
    /// Grid of the candidate pitches, deg. Default 5.
    pub pitch_step_deg: f64,
    /// Cost of a degree of pitch change against a degree of heading change. Default 2.
    pub pitch_weight: f64,
    /// Cost of passing an obstacle on the other side than the committed one while its centre
    /// is beyond `side_change_range_m`, deg. Default 20: enough to hold a side through the
    /// small swings of the safe set, not so much that a side chosen a minute before the
    /// encounter (when the guard first sees a conflict far out) is held when the obstacles'
    /// motion makes the other side the short way round (Fig. 17).
    pub side_change_cost_deg: f64,
    /// The same within `side_change_range_m`, deg. Default 100: close in, a change of side
    /// means crossing the obstacle's path again (a crossing obstacle passed ahead after it
    /// was being passed astern); at 20 the command flips from side to side while the
    /// obstacle closes.
    pub side_change_near_cost_deg: f64,
    /// Range of an obstacle's centre within which a side change costs
    /// `side_change_near_cost_deg`, m. Default 150 m, the paper's avoidance onset.
    pub side_change_range_m: f64,
    /// Cost of passing an uncommitted obstacle with it to starboard, deg. Default 10: a
    /// symmetric conflict (head-on, an obstacle on the track) goes to starboard.
    pub starboard_bias_deg: f64,
    /// Slack the proposed direction needs before it is flown again once the guard acted, m.
    /// Default 5 m.
    pub release_margin_m: f64,
    /// Cost of a degree of change from the guard's own previous command (heading, and pitch
    /// times `pitch_weight`), against a degree of change from the proposed direction. Default
    /// 0.25: once avoiding, the vehicle holds its manoeuvre instead of chasing the cheapest
    /// direction of the moment, which with two obstacles swings from side to side.
    pub continuity_weight: f64,
    /// Cost of a degree of heading beyond 90 deg from the leg's course. Default 2: turning
    /// back is the last resort, not the nearest safe direction (it is where loops begin).
    pub reverse_weight: f64,
    /// Half the horizontal and vertical field of view of the vehicle's obstacle sensor, deg,
    /// `[horizontal, vertical]`: the guard prefers directions that keep every obstacle it is
    /// avoiding and that still closes within `view_margin_deg` of its edges, since a
    /// forward-looking sonar loses what it turns away from (its track coasts, then is dropped,
    /// and the obstacle comes back as a new contact too close to avoid). Left out: no limit
    /// (the ideal sensor). The supervisor fills it in from a realistic sonar's
    /// `half_fov_horizontal_deg` and `half_fov_vertical_deg` when the launch file does not set
    /// it.
    pub view_half_angles_deg: Option<[f64; 2]>,
    /// How far inside the field of view's edges an avoided obstacle should stay, deg.
    /// Default 10.
    pub view_margin_deg: f64,
    /// Cost of a degree by which an avoided, closing obstacle lies beyond that, against a
    /// degree of heading change. Default 1.
    pub view_weight: f64,
    /// Cost of leaving an obstacle's encounter unresolved, deg: a direction that is safe over
    /// the horizon but at its end still has the obstacle closing within the watch radius, or
    /// within `side_change_range_m` at all (running ahead of a faster crossing obstacle,
    /// escorting one that moves alongside), pays this per such obstacle. Default 100, more
    /// than a side change close in: of two safe directions (ahead of a crossing obstacle or
    /// astern of it) the one that ends the encounter is flown; a direction safe within the
    /// horizon is still preferred to none.
    pub unresolved_cost_deg: f64,
    /// Margin added per second to an obstacle's closest approach, m/s: the straight-line
    /// forecast of a turning vehicle and of a tracked obstacle is off by more the further
    /// ahead it looks. Default 0.1 m/s (10 m more for a closest approach 100 s ahead): on the
    /// tuning campaign it takes the collisions of a fixed 10 m from 3 to 0 and the near
    /// misses from 44 to 33 in 1500; a fixed 20 m does better there but closes the gap
    /// Fig. 17's vehicle passes through, and it goes round both obstacles 165 m off the
    /// track.
    pub margin_growth_mps: f64,
    /// The most `margin_growth_mps` adds, m. Default 10 m.
    pub margin_growth_max_m: f64,
    /// Cost of a candidate more than `switch_angle_deg` from the guard's previous command while
    /// an obstacle is within `side_change_range_m`, deg. Default 40: close in, two quite
    /// different manoeuvres (ahead of a crossing obstacle or astern of it, a turn or a dive)
    /// can cost about the same, and the cheapest of the moment then flips between them from
    /// cycle to cycle while the vehicle, flying neither, closes in (on the tuning campaign:
    /// 33 near misses in 1500 without it, 20 with it). Farther out the choice stays free:
    /// with the cost at any range, from 10 deg up, Fig. 17's vehicle holds the side it chose a
    /// minute before the encounter and goes round both obstacles 150 m off the track.
    pub switch_cost_deg: f64,
    /// Angle between the previous command and a candidate beyond which `switch_cost_deg`
    /// applies, deg. Default 45.
    pub switch_angle_deg: f64,
    /// How much more an obstacle's view cost weighs per m/s of its track's velocity standard
    /// deviation, s/m: the cost is multiplied by `1 + view_velocity_std_weight * std`.
    /// Default 6: a track the sonar has held for a while (0.07 m/s) weighs 1.4 times, a young
    /// one (1 to 2 m/s after a few detections) 7 to 13 times. A young track's velocity, and
    /// the side the guard commits to on it, firm up only while the obstacle stays in view; a
    /// vehicle that runs ahead of a crossing obstacle it has just seen, and so turns it out of
    /// the field of view, flies on a forecast that coasts on that first velocity and meets
    /// the obstacle again too close. On the tuning campaign, through the sonar: 3 avoidable
    /// collisions in encounters seen before the onset at 0, 1 at 2, none from 4 to 12; near
    /// misses 91 at 0, 75 at 6; loops 17 at 0, 19 to 23 from 4 to 12.
    pub view_velocity_std_weight: f64,
}

impl Default for GuardConfig {
    fn default() -> Self {
        GuardConfig {
            enabled: None,
            margin_m: 10.0,
            repulsion_scale: 0.125,
            watch_radius_m: 300.0,
            horizon_s: 120.0,
            turn_rate_dps: 6.0,
            heading_step_deg: 5.0,
            pitch_step_deg: 5.0,
            pitch_weight: 2.0,
            side_change_cost_deg: 20.0,
            side_change_near_cost_deg: 100.0,
            side_change_range_m: 150.0,
            starboard_bias_deg: 10.0,
            release_margin_m: 5.0,
            continuity_weight: 0.25,
            reverse_weight: 2.0,
            view_half_angles_deg: None,
            view_margin_deg: 10.0,
            view_weight: 1.0,
            unresolved_cost_deg: 100.0,
            margin_growth_mps: 0.1,
            margin_growth_max_m: 10.0,
            switch_cost_deg: 40.0,
            switch_angle_deg: 45.0,
            view_velocity_std_weight: 6.0,
        }
    }
}

const POSITIVE: &str = "finite and > 0";
const NON_NEGATIVE: &str = "finite and >= 0";

impl GuardConfig {
    /// Checks the values.
    pub fn validate(&self) -> Result<(), PlannerConfigError> {
        for (key, value, strict) in [
            ("guard.margin_m", self.margin_m, false),
            ("guard.watch_radius_m", self.watch_radius_m, false),
            ("guard.repulsion_scale", self.repulsion_scale, false),
            ("guard.horizon_s", self.horizon_s, true),
            ("guard.turn_rate_dps", self.turn_rate_dps, true),
            ("guard.heading_step_deg", self.heading_step_deg, true),
            ("guard.pitch_step_deg", self.pitch_step_deg, true),
            ("guard.pitch_weight", self.pitch_weight, false),
            (
                "guard.side_change_cost_deg",
                self.side_change_cost_deg,
                false,
            ),
            (
                "guard.side_change_near_cost_deg",
                self.side_change_near_cost_deg,
                false,
            ),
            ("guard.side_change_range_m", self.side_change_range_m, false),
            ("guard.starboard_bias_deg", self.starboard_bias_deg, false),
            ("guard.release_margin_m", self.release_margin_m, false),
            ("guard.continuity_weight", self.continuity_weight, false),
            ("guard.reverse_weight", self.reverse_weight, false),
            ("guard.view_margin_deg", self.view_margin_deg, false),
            ("guard.view_weight", self.view_weight, false),
            ("guard.unresolved_cost_deg", self.unresolved_cost_deg, false),
            ("guard.margin_growth_mps", self.margin_growth_mps, false),
            ("guard.margin_growth_max_m", self.margin_growth_max_m, false),
            ("guard.switch_cost_deg", self.switch_cost_deg, false),
            ("guard.switch_angle_deg", self.switch_angle_deg, false),
            (
                "guard.view_velocity_std_weight",
                self.view_velocity_std_weight,
                false,
            ),
        ] {
            check(
                key,
                value,
                0.0,
                strict,
                if strict { POSITIVE } else { NON_NEGATIVE },
            )?;
        }
        if let Some(view) = self.view_half_angles_deg {
            for (i, value) in view.into_iter().enumerate() {
                if !(value.is_finite() && value > 0.0 && value <= 180.0) {
                    return Err(PlannerConfigError::InvalidSetting {
                        key: format!("extensions.guard.view_half_angles_deg[{i}]"),
                        value,
                        requirement: "finite, > 0 and <= 180",
                    });
                }
            }
        }
        if self.switch_angle_deg > 180.0 {
            return Err(PlannerConfigError::InvalidSetting {
                key: "extensions.guard.switch_angle_deg".into(),
                value: self.switch_angle_deg,
                requirement: "at most 180",
            });
        }
        for (key, value) in [
            ("guard.heading_step_deg", self.heading_step_deg),
            ("guard.pitch_step_deg", self.pitch_step_deg),
        ] {
            if value > 90.0 {
                return Err(PlannerConfigError::InvalidSetting {
                    key: format!("extensions.{key}"),
                    value,
                    requirement: "at most 90",
                });
            }
        }
        Ok(())
    }
}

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

/// `angle` (rad, in (-2 pi, 2 pi]: a difference or sum of two angles of (-pi, pi]) wrapped into
/// (-pi, pi] with one correction, not a floating-point remainder.
fn wrap_once(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if angle > PI {
        angle - TAU
    } else if angle <= -PI {
        angle + TAU
    } else {
        angle
    }
}

/// `acos(x)` for `x` in [-1, 1] to within 7e-5 rad (Abramowitz and Stegun 4.4.45): enough for
/// the time a turn takes, and a few times cheaper than the library's in the guard's inner loop.
fn fast_acos(x: f64) -> f64 {
    let a = x.abs().min(1.0);
    let r =
        (1.0 - a).sqrt() * (1.570_728_8 + a * (-0.212_114_4 + a * (0.074_261_0 - a * 0.018_729_3)));
    if x >= 0.0 {
        r
    } else {
        std::f64::consts::PI - r
    }
}

/// A direction to fly: heading and pitch, rad, and the unit vector, NED.
#[derive(Debug, Clone, Copy)]
struct Direction {
    heading_rad: f64,
    pitch_rad: f64,
    unit: Vector3<f64>,
}

impl Direction {
    fn new(heading_rad: f64, pitch_rad: f64) -> Direction {
        let (sp, cp) = pitch_rad.sin_cos();
        let (sh, ch) = heading_rad.sin_cos();
        Direction {
            heading_rad,
            pitch_rad,
            unit: Vector3::new(cp * ch, cp * sh, -sp),
        }
    }
}

/// Closest approach of `r + w t` over `[0, t_max]`: (squared distance, relative position
/// there, its time).
fn closest2(r: &Vector3<f64>, w: &Vector3<f64>, t_max: f64) -> (f64, Vector3<f64>, f64) {
    let ww = w.norm_squared();
    let t = if ww > 0.0 {
        (-r.dot(w) / ww).clamp(0.0, t_max.max(0.0))
    } else {
        0.0
    };
    let m = r + w * t;
    (m.norm_squared(), m, t)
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

    /// The extra cost of a pitch change `delta` (rad, from the proposed pitch) that takes the
    /// vehicle off a climbing or diving leg to the side it is slow to come back from: above a
    /// diving leg it can return only at the pitch limit less the leg's dive (10 deg on the
    /// paper's 35 deg dive against the 45 deg limit), against about 45 deg beside a leg. The
    /// pitch weight is raised by the ratio of the two return rates,
    /// `sin(45 deg) / sin(limit - |leg pitch|)`, for the part of the change toward that side.
    fn climb_penalty(&self, leg_pitch_rad: f64, max_pitch_rad: f64) -> impl Fn(f64) -> f64 {
        let room = (max_pitch_rad.abs() - leg_pitch_rad.abs()).max(RETURN_ROOM_FLOOR_RAD);
        let ratio = (std::f64::consts::FRAC_PI_4.sin() / room.sin()).max(1.0);
        let weight = self.config.pitch_weight * (ratio - 1.0);
        // Away from a diving leg is up, from a climbing one down.
        let away = if leg_pitch_rad < 0.0 { 1.0 } else { -1.0 };
        let level = leg_pitch_rad.abs() < 1e-9;
        move |delta: f64| {
            if level {
                0.0
            } else {
                weight * (away * delta).max(0.0).to_degrees()
            }
        }
    }

    /// The cost of leaving the guard's previous command and of turning back.
    fn manoeuvre_cost(
        &self,
        heading_rad: f64,
        pitch_rad: f64,
        leg_course_rad: f64,
        any_near: bool,
    ) -> f64 {
        let c = &self.config;
        let mut cost = 0.0;
        if let Some((h, p)) = self.last_command {
            cost += c.continuity_weight
                * (wrap_once(heading_rad - h).abs().to_degrees()
                    + c.pitch_weight * (pitch_rad - p).abs().to_degrees());
            if any_near && c.switch_cost_deg > 0.0 {
                let before = Direction::new(h, p).unit;
                let after = Direction::new(heading_rad, pitch_rad).unit;
                if before.dot(&after) < c.switch_angle_deg.to_radians().cos() {
                    cost += c.switch_cost_deg;
                }
            }
        }
        let off_course = wrap_once(heading_rad - leg_course_rad).abs().to_degrees();
        cost + c.reverse_weight * (off_course - 90.0).max(0.0)
    }

    /// The cost of having an avoided obstacle that still closes (committed, or in conflict
    /// with the proposed direction) near or beyond the edge of the sensor's field of view
    /// when flying `(heading, pitch)`.
    fn view_cost(
        &self,
        threats: &[Option<Threat>],
        proposed: &Evaluation,
        needed: f64,
        (heading_rad, pitch_rad): (f64, f64),
    ) -> f64 {
        let c = &self.config;
        let Some([half_h, half_v]) = c.view_half_angles_deg else {
            return 0.0;
        };
        let mut cost = 0.0;
        for (t, slack) in threats.iter().flatten().zip(proposed.slacks.iter()) {
            let avoided = *slack < needed || self.committed(t.id).is_some();
            if !avoided || t.receding {
                continue;
            }
            let r = t.relative_position_m;
            let azimuth = wrap_once(r.y.atan2(r.x) - heading_rad).abs().to_degrees();
            let elevation = ((-r.z).atan2(r.x.hypot(r.y)) - pitch_rad)
                .abs()
                .to_degrees();
            cost += c.view_weight
                * (1.0 + c.view_velocity_std_weight * t.velocity_std_mps)
                * ((azimuth - (half_h - c.view_margin_deg)).max(0.0)
                    + (elevation - (half_v - c.view_margin_deg)).max(0.0));
        }
        cost
    }

    /// The margin added for a closest approach `at_s` ahead, m.
    fn growth_m(&self, at_s: f64) -> f64 {
        (self.config.margin_growth_mps * at_s).min(self.config.margin_growth_max_m)
    }

    fn side_cost(&self, threats: &[Option<Threat>], e: &Evaluation) -> f64 {
        let mut cost = 0.0;
        for (t, side) in threats.iter().flatten().zip(e.sides.iter()) {
            match self.committed(t.id) {
                Some(committed) => {
                    if *side != Side::Neither && committed != Side::Neither && *side != committed {
                        cost += if t.near {
                            self.config.side_change_near_cost_deg
                        } else {
                            self.config.side_change_cost_deg
                        };
                    }
                }
                None => {
                    if *side == Side::Starboard {
                        cost += self.config.starboard_bias_deg;
                    }
                }
            }
        }
        cost
    }

    /// True when flying `direction` keeps every obstacle beyond its safe distance (the
    /// fast test of [`Self::evaluate`]: squared distances, no sides, stopping at the first
    /// conflict).
    fn is_safe(&self, threats: &[Option<Threat>], ctx: &Context, direction: &Direction) -> bool {
        let u = direction.unit;
        let lag_s = ctx.lag_s(&u);
        let new_velocity = u * ctx.speed_mps;
        threats.iter().flatten().all(|t| {
            let safe2 = |at_s: f64| {
                let safe = t.safe_distance_m + self.growth_m(at_s);
                safe * safe
            };
            let (d2_turn, _, t_turn) =
                closest2(&t.relative_position_m, &t.relative_velocity_mps, lag_s);
            if d2_turn < safe2(t_turn) {
                return false;
            }
            let r = t.relative_position_m + t.relative_velocity_mps * lag_s;
            let w = t.velocity_mps - new_velocity;
            let (d2_after, _, t_after) = closest2(&r, &w, ctx.horizon_s - lag_s);
            d2_after >= safe2(lag_s + t_after)
        })
    }

    /// Every obstacle's slack and side when flying `direction`.
    fn evaluate(
        &self,
        threats: &[Option<Threat>],
        ctx: &Context,
        direction: &Direction,
    ) -> Evaluation {
        let u = direction.unit;
        let lag_s = ctx.lag_s(&u);
        let new_velocity = u * ctx.speed_mps;
        let mut e = Evaluation {
            slack_m: f64::INFINITY,
            slacks: [f64::INFINITY; MAX_OBSTACLES],
            sides: [Side::Neither; MAX_OBSTACLES],
            unresolved: 0,
        };
        for ((slot, slack_slot), t) in e
            .sides
            .iter_mut()
            .zip(e.slacks.iter_mut())
            .zip(threats.iter().flatten())
        {
            let (d2_turn, _, t_turn) =
                closest2(&t.relative_position_m, &t.relative_velocity_mps, lag_s);
            let r = t.relative_position_m + t.relative_velocity_mps * lag_s;
            let w = t.velocity_mps - new_velocity;
            let (d2_after, m, t_after) = closest2(&r, &w, ctx.horizon_s - lag_s);
            let slack = (d2_turn.sqrt() - self.growth_m(t_turn))
                .min(d2_after.sqrt() - self.growth_m(lag_s + t_after))
                - t.safe_distance_m;
            *slack_slot = slack;
            e.slack_m = e.slack_m.min(slack);
            // Not left behind within the horizon: at its end still closing and watched, or
            // still near.
            if slack >= 0.0 {
                let left = ctx.horizon_s - lag_s;
                let end = r + w * left;
                let end2 = end.norm_squared();
                if (end.dot(&w) < 0.0 && end2 < ctx.watch2_m2) || end2 < ctx.near2_m2 {
                    e.unresolved += 1;
                }
            }
            // Which side of the vehicle the obstacle lies on at the closest approach (squared
            // comparisons: no root).
            let across = u.x * m.y - u.y * m.x;
            let level2 = m.x * m.x + m.y * m.y;
            *slot = if level2 <= 1e-18 || across * across < 0.01 * m.norm_squared() {
                Side::Neither
            } else if across > 0.0 {
                Side::Starboard
            } else {
                Side::Port
            };
        }
        e
    }
}
