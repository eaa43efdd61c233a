//! What the planner reads each cycle: the vehicle's navigation state and the tracked obstacles.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The vehicle's state, as navigation estimates it. NED world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct VehicleInput {
    /// Position in NED (x north, y east, z down), m.
    pub position_m: Vector3<f64>,
    /// Velocity over ground in NED (world frame, not body frame), m/s.
    pub velocity_mps: Vector3<f64>,
    /// Yaw (heading) psi, rad: 0 north, positive turning toward east (clockwise seen from
    /// above), zyx Euler angle.
    pub yaw_rad: f64,
    /// Pitch theta, rad: positive nose up (climbing), zyx Euler angle.
    pub pitch_rad: f64,
}

impl VehicleInput {
    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        vector_is_finite(&self.position_m)
            && vector_is_finite(&self.velocity_mps)
            && self.yaw_rad.is_finite()
            && self.pitch_rad.is_finite()
    }
}

/// One tracked obstacle: a sphere with a centre, a velocity and a radius.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ObstacleInput {
    /// Track id, passed through to the output.
    pub id: u32,
    /// Centre in NED, m.
    pub position_m: Vector3<f64>,
    /// Velocity in NED, m/s.
    pub velocity_mps: Vector3<f64>,
    /// Radius of the obstacle's sphere (paper: 60 m), m. Used for the clearance figures; the
    /// onset of avoidance is on the centre distance (see
    /// [`PlannerConfig::avoidance_radius_m`](crate::PlannerConfig::avoidance_radius_m)).
    pub radius_m: f64,
    /// Standard deviation of the velocity along its least certain direction (the square root
    /// of the largest eigenvalue of the velocity block of the track's covariance), m/s; 0 for
    /// an exact velocity (the ideal sensor). Large for a young track, whose velocity rests on
    /// a few detections.
    pub velocity_std_mps: f64,
}

impl ObstacleInput {
    /// True when every number is finite and neither the radius nor the velocity deviation is
    /// negative: the planner ignores (and counts) obstacles for which this is false.
    pub fn is_valid(&self) -> bool {
        vector_is_finite(&self.position_m)
            && vector_is_finite(&self.velocity_mps)
            && self.radius_m.is_finite()
            && self.radius_m >= 0.0
            && self.velocity_std_mps.is_finite()
            && self.velocity_std_mps >= 0.0
    }
}

pub(crate) fn vector_is_finite(v: &Vector3<f64>) -> bool {
    v.iter().all(|c| c.is_finite())
}
