//! The world as a launch file gives it: [`WorldObstacle`]s, spheres moving at constant velocity,
//! and the checks every set of them must pass ([`validate_obstacles`], refused with
//! [`WorldError`]). The plant's `World` makes the same checks through [`validate_obstacles`]
//! before it moves them.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One obstacle of the world as the launch file gives it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldObstacle {
    pub id: u32,
    /// Centre at time 0, NED, m.
    pub position_m: [f64; 3],
    /// Constant velocity, NED, m/s.
    pub velocity_mps: [f64; 3],
    /// Sphere radius, m.
    pub radius_m: f64,
}

/// Why a set of obstacles was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WorldError {
    #[error("obstacle {id}: `{field}` is not finite")]
    NotFinite { id: u32, field: &'static str },
    #[error("obstacle {id}: radius {radius_m} m must be positive")]
    RadiusNotPositive { id: u32, radius_m: f64 },
    #[error("obstacle id {id} appears more than once")]
    DuplicateId { id: u32 },
}

/// `Ok` when every obstacle's numbers are finite, every radius is positive and no id appears
/// twice; otherwise the first fault, in the order of `obstacles` (per obstacle: position,
/// velocity, radius, then its id against the ones before it).
pub fn validate_obstacles(obstacles: &[WorldObstacle]) -> Result<(), WorldError> {
    for (i, o) in obstacles.iter().enumerate() {
        let id = o.id;
        if !o.position_m.iter().all(|v| v.is_finite()) {
            return Err(WorldError::NotFinite {
                id,
                field: "position_m",
            });
        }
        if !o.velocity_mps.iter().all(|v| v.is_finite()) {
            return Err(WorldError::NotFinite {
                id,
                field: "velocity_mps",
            });
        }
        if !o.radius_m.is_finite() {
            return Err(WorldError::NotFinite {
                id,
                field: "radius_m",
            });
        }
        if o.radius_m <= 0.0 {
            return Err(WorldError::RadiusNotPositive {
                id,
                radius_m: o.radius_m,
            });
        }
        if obstacles[..i].iter().any(|other| other.id == id) {
            return Err(WorldError::DuplicateId { id });
        }
    }
    Ok(())
}
