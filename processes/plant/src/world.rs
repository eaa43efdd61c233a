//! The simulated world: spherical [`Obstacle`]s moving at constant velocity, in a [`World`]
//! built from the launch file's [`WorldObstacle`]s and checked as the configuration checks them.

use auv_stage_config::plant::{validate_obstacles, WorldError, WorldObstacle};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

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

impl From<&WorldObstacle> for Obstacle {
    /// The obstacle a launch file gives, at time 0.
    fn from(o: &WorldObstacle) -> Obstacle {
        Obstacle {
            id: o.id,
            position_m: Vector3::from(o.position_m),
            velocity_mps: Vector3::from(o.velocity_mps),
            radius_m: o.radius_m,
        }
    }
}

impl From<&Obstacle> for WorldObstacle {
    /// The obstacle's numbers as a launch file writes them.
    fn from(o: &Obstacle) -> WorldObstacle {
        WorldObstacle {
            id: o.id,
            position_m: o.position_m.into(),
            velocity_mps: o.velocity_mps.into(),
            radius_m: o.radius_m,
        }
    }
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
    /// non-positive radii and duplicate ids ([`validate_obstacles`], the launch file's check).
    pub fn new(obstacles: Vec<Obstacle>) -> Result<World, WorldError> {
        let plain: Vec<WorldObstacle> = obstacles.iter().map(WorldObstacle::from).collect();
        validate_obstacles(&plain)?;
        Ok(World {
            current: obstacles.clone(),
            initial: obstacles,
            time_s: 0.0,
        })
    }

    /// The world at time 0 of a launch file's obstacles (see [`World::new`]).
    pub fn from_obstacles(obstacles: &[WorldObstacle]) -> Result<World, WorldError> {
        World::new(obstacles.iter().map(Obstacle::from).collect())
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
