//! The guard's tunables ([`GuardConfig`]) and their validation.

use serde::{Deserialize, Serialize};

use super::value::check;
use crate::planner::PlannerConfigError;
use auv_vocabulary::check::positive;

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
                let key = format!("extensions.guard.view_half_angles_deg[{i}]");
                if !(positive(&key, value).is_ok() && value <= 180.0) {
                    return Err(PlannerConfigError::InvalidSetting {
                        key,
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
