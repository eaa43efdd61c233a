//! The simulated world: spherical obstacles moving at constant velocity.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::plant::{check_dt, StepError};

/// One spherical obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Identifier, unique in its world.
    pub id: u32,
    /// Centre in NED, m (at the world's current time).
    pub position_m: Vector3<f64>,
    /// Constant velocity in NED, m/s.
    pub velocity_mps: Vector3<f64>,
    /// Radius of the sphere, m; positive.
    pub radius_m: f64,
}

impl Obstacle {
    /// The obstacle `t_s` seconds after this one, `position + velocity * t`.
    pub fn at(&self, t_s: f64) -> Obstacle {
        Obstacle {
            position_m: self.position_m + self.velocity_mps * t_s,
            ..*self
        }
    }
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

/// The longest step [`World::step`] accepts, s: a day. The motion is exact for any step; the
/// bound only refuses nonsense.
pub const WORLD_MAX_STEP_S: f64 = 86_400.0;

/// Obstacles moving at constant velocity. Positions are computed from the start positions and
/// the elapsed time (`p0 + v t`), never by summing increments, so they are exact (to rounding)
/// however many steps are taken.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    initial: Vec<Obstacle>,
    current: Vec<Obstacle>,
    time_s: f64,
}

impl World {
    /// A world at time 0 with `obstacles` at their start positions. Refuses non-finite numbers,
    /// non-positive radii and duplicate ids.
    pub fn new(obstacles: Vec<Obstacle>) -> Result<World, WorldError> {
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
        Ok(World {
            current: obstacles.clone(),
            initial: obstacles,
            time_s: 0.0,
        })
    }

    /// The obstacles at the current time.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.current
    }

    /// Time since the start, s.
    /// Moves the world to time `t_s` (obstacles move analytically, so any time is exact).
    pub fn set_time(&mut self, t_s: f64) -> Result<(), StepError> {
        if !(t_s.is_finite() && t_s >= 0.0) {
            return Err(StepError::DtNotFinite(t_s));
        }
        self.time_s = t_s;
        for (now, start) in self.current.iter_mut().zip(&self.initial) {
            *now = start.at(t_s);
        }
        Ok(())
    }

    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Advances every obstacle by `dt_s` (finite, not negative, at most [`WORLD_MAX_STEP_S`]).
    /// On an error nothing changes.
    pub fn step(&mut self, dt_s: f64) -> Result<(), StepError> {
        check_dt(dt_s, WORLD_MAX_STEP_S)?;
        self.time_s += dt_s;
        let t = self.time_s;
        for (now, start) in self.current.iter_mut().zip(&self.initial) {
            *now = start.at(t);
        }
        Ok(())
    }
}
