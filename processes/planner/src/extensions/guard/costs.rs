//! How the guard scores a candidate direction: its safety against every threat, the cost of
//! the manoeuvre, of losing a young track from view, of a side against a commitment, and the
//! climb penalty.

use super::*;

impl Guard {
    /// The extra cost of a pitch change `delta` (rad, from the proposed pitch) that takes the
    /// vehicle off a climbing or diving leg to the side it is slow to come back from: above a
    /// diving leg it can return only at the pitch limit less the leg's dive (10 deg on the
    /// paper's 35 deg dive against the 45 deg limit), against about 45 deg beside a leg. The
    /// pitch weight is raised by the ratio of the two return rates,
    /// `sin(45 deg) / sin(limit - |leg pitch|)`, for the part of the change toward that side.
    pub(super) fn climb_penalty(
        &self,
        leg_pitch_rad: f64,
        max_pitch_rad: f64,
    ) -> impl Fn(f64) -> f64 {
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
    pub(super) fn manoeuvre_cost(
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
    pub(super) fn view_cost(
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
    pub(super) fn growth_m(&self, at_s: f64) -> f64 {
        (self.config.margin_growth_mps * at_s).min(self.config.margin_growth_max_m)
    }

    pub(super) fn side_cost(&self, threats: &[Option<Threat>], e: &Evaluation) -> f64 {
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
    pub(super) fn is_safe(
        &self,
        threats: &[Option<Threat>],
        ctx: &Context,
        direction: &Direction,
    ) -> bool {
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
    pub(super) fn evaluate(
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
