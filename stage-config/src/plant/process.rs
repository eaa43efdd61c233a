//! What the plant process is started with: [`PlantProcessConfig`], with its [`ClockMode`], the
//! [`ResumePoint`] of a restart and its validation ([`ProcessConfigError`]).

use super::config::{InitialCondition, PlantConfig, PlantConfigError};
use super::world::{validate_obstacles, WorldError, WorldObstacle};
use serde::{Deserialize, Serialize};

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
/// start of that cycle (from the last navigation state the supervisor saw). `auv-plant` turns it
/// into the vehicle's state (`VehicleState::resumed_at`).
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

    /// `Ok` when the control period and the time limit are positive and finite, the plant's
    /// tunables and the start condition pass their own checks and the obstacles make a world
    /// ([`validate_obstacles`]).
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
        validate_obstacles(&self.obstacles)?;
        Ok(())
    }
}
