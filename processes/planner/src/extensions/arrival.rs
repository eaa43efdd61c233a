//! The arrival layer: a waypoint is reached only within the acceptance radius, and a missed
//! one is approached again along a leg the vehicle can fly.

use super::ArrivalConfig;
use crate::geometry::{Leg, LENGTH_EPSILON_M};
use nalgebra::Vector3;

/// Where a re-approach stands.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Flying the mission's leg.
    Mission,
    /// Flying on past the missed waypoint.
    Outbound(Leg),
    /// Flying back to it.
    Inbound(Leg),
}

/// What the arrival layer decided this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArrivalStep {
    /// Fly this leg (the mission's, or one of a re-approach).
    Fly(Leg),
    /// The waypoint is reached: go on with the next leg.
    Reached,
    /// The waypoint was missed `max_approaches` times: the mission ends.
    GaveUp,
}

/// The arrival layer's state for the current waypoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Arrival {
    config: ArrivalConfig,
    misses: u32,
    phase: Phase,
}

impl Arrival {
    /// The layer at the start of a waypoint.
    pub fn new(config: ArrivalConfig) -> Arrival {
        Arrival {
            config,
            misses: 0,
            phase: Phase::Mission,
        }
    }

    /// How often the current waypoint has been missed.
    pub fn misses(&self) -> u32 {
        self.misses
    }

    /// True while a re-approach is flown.
    pub fn reapproaching(&self) -> bool {
        self.phase != Phase::Mission
    }

    /// One cycle on `mission_leg` with the vehicle at `position_m` moving at `velocity_mps`.
    pub fn step(
        &mut self,
        mission_leg: &Leg,
        position_m: &Vector3<f64>,
        velocity_mps: &Vector3<f64>,
        acceptance_radius_m: f64,
    ) -> ArrivalStep {
        let leg = match self.phase {
            Phase::Mission => *mission_leg,
            Phase::Inbound(leg) => leg,
            Phase::Outbound(out) => {
                if out.along_track_m(position_m) < out.length_m() {
                    return ArrivalStep::Fly(out);
                }
                let back = self.inbound(&out, mission_leg);
                self.phase = Phase::Inbound(back);
                back
            }
        };
        let waypoint = leg.end_m();
        if (waypoint - position_m).norm() <= acceptance_radius_m {
            self.misses = 0;
            self.phase = Phase::Mission;
            return ArrivalStep::Reached;
        }
        if leg.along_track_m(position_m) < leg.length_m() {
            return ArrivalStep::Fly(leg);
        }
        self.misses += 1;
        if self.misses >= self.config.max_approaches {
            return ArrivalStep::GaveUp;
        }
        let out = self.outbound(mission_leg, position_m, velocity_mps);
        self.phase = Phase::Outbound(out);
        ArrivalStep::Fly(out)
    }

    /// The leg on past the missed waypoint: from the vehicle, level, in the leg's horizontal
    /// direction (the vehicle's when the leg is vertical), long enough for the leg back to keep
    /// within the slope limit. The leg back is then the mission leg's own line, flown the
    /// other way: what lay before the waypoint (an obstacle near it, as often as not the
    /// reason for the miss) is now behind it.
    fn outbound(
        &self,
        mission_leg: &Leg,
        position_m: &Vector3<f64>,
        velocity_mps: &Vector3<f64>,
    ) -> Leg {
        let waypoint = mission_leg.end_m();
        let level = |v: Vector3<f64>| Vector3::new(v.x, v.y, 0.0).try_normalize(LENGTH_EPSILON_M);
        let away = level(mission_leg.direction())
            .or_else(|| level(*velocity_mps))
            .unwrap_or_else(Vector3::x);
        let rise = (position_m.z - waypoint.z).abs();
        let slope = self.config.reapproach_max_slope_deg.to_radians();
        let length = self.config.reapproach_distance_m.max(rise / slope.tan());
        let mut end = waypoint + away * length;
        end.z = position_m.z;
        // The vehicle is past the waypoint's plane, so the end lies ahead of it: the leg has a
        // length. Should it not (the vehicle already that far out), go on by the distance.
        Leg::new(*position_m, end)
            .or_else(|| Leg::new(*position_m, end + away * length))
            .unwrap_or(*mission_leg)
    }

    /// The leg back from the end of `out` to the mission leg's waypoint.
    fn inbound(&self, out: &Leg, mission_leg: &Leg) -> Leg {
        Leg::new(out.end_m(), mission_leg.end_m()).unwrap_or(*mission_leg)
    }
}
