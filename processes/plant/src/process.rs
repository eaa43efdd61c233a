//! What the plant process is started with.

use crate::{InitialCondition, Obstacle, PlantConfig, PlantConfigError, World, WorldError};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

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

/// How time advances in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClockMode {
    /// The plant advances when the fin command of the cycle has arrived: as fast as the
    /// pipeline allows, deterministic, simulation time in the log.
    Lockstep,
    /// The plant ticks on the wall clock at the control rate, at absolute times (no drift);
    /// a fin command later than the end-to-end deadline is replaced by the last good one.
    Realtime,
}

/// The plant process's configuration, written by the supervisor to its standard input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantProcessConfig {
    /// Length of one control cycle, s: the plant advances by this per fin command.
    pub control_period_s: f64,
    /// The plant ends the run after the cycle that reaches this simulation time, s.
    pub time_limit_s: f64,
    pub initial: InitialCondition,
    pub plant: PlantConfig,
    pub obstacles: Vec<WorldObstacle>,
    pub clock: ClockMode,
    /// Real time: how long after publishing the navigation state of a cycle the plant waits
    /// for its fin command, s (the end-to-end deadline).
    pub fin_deadline_s: f64,
    /// Real time: after this long without a good fin command the plant centres the fins, s.
    pub fin_hold_timeout_s: f64,
    /// Set when the plant is restarted: where the run stands.
    pub resume: Option<ResumePoint>,
}

/// Where a restarted plant goes on: the cycle it publishes first and the vehicle's state at the
/// start of that cycle (from the last navigation state the supervisor saw).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResumePoint {
    pub cycle: u64,
    pub position_m: [f64; 3],
    pub euler_rad: [f64; 3],
    pub velocity_body_mps: [f64; 3],
    pub rates_body_radps: [f64; 3],
    pub rudder_rad: f64,
    pub stern_rad: f64,
    pub propeller_radps: f64,
}

impl ResumePoint {
    /// The vehicle state of the resume point at simulation time `time_s`.
    pub fn state(&self, time_s: f64) -> crate::VehicleState {
        crate::VehicleState {
            time_s,
            position_m: Vector3::from(self.position_m),
            euler_rad: Vector3::from(self.euler_rad),
            velocity_body_mps: Vector3::from(self.velocity_body_mps),
            rates_body_radps: Vector3::from(self.rates_body_radps),
            rudder_rad: self.rudder_rad,
            stern_rad: self.stern_rad,
            propeller_radps: self.propeller_radps,
        }
    }
}

/// Why a [`PlantProcessConfig`] was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProcessConfigError {
    #[error("control period, time limit, fin deadline and hold timeout must be positive and finite ({0}, {1})")]
    BadTiming(f64, f64),
    #[error(transparent)]
    Plant(#[from] PlantConfigError),
    #[error(transparent)]
    World(#[from] WorldError),
}

impl PlantProcessConfig {
    /// The number of cycles the run lasts at most.
    pub fn max_cycles(&self) -> u64 {
        (self.time_limit_s / self.control_period_s).ceil().max(1.0) as u64
    }

    /// The world at time 0.
    pub fn world(&self) -> Result<World, ProcessConfigError> {
        let obstacles = self
            .obstacles
            .iter()
            .map(|o| Obstacle {
                id: o.id,
                position_m: Vector3::from(o.position_m),
                velocity_mps: Vector3::from(o.velocity_mps),
                radius_m: o.radius_m,
            })
            .collect();
        Ok(World::new(obstacles)?)
    }

    pub fn validate(&self) -> Result<(), ProcessConfigError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(self.control_period_s) && ok(self.time_limit_s)) {
            return Err(ProcessConfigError::BadTiming(
                self.control_period_s,
                self.time_limit_s,
            ));
        }
        self.plant.validate()?;
        self.initial.validate()?;
        self.world()?;
        Ok(())
    }
}
