//! The plant's configuration: its tunables [`PlantConfig`] and the vehicle's start
//! [`InitialCondition`] (both refused through [`PlantConfigError`]), the obstacles of the world
//! as a launch file gives them ([`WorldObstacle`], checked by [`validate_obstacles`] with
//! [`WorldError`]), and what the plant process is started with, [`PlantProcessConfig`] (its
//! [`ClockMode`], a restart's [`ResumePoint`], refused through [`ProcessConfigError`]). The
//! vehicle's constants, which the checks and the model share, are in [`coefficients`].
//!
//! All of it is data and its validation: the model these numbers configure (the dynamics, the
//! integration, the moving obstacles) is `auv-plant`'s, which re-exports every item here at
//! its own root.

pub mod coefficients;
mod config;
mod process;
mod world;

pub use config::{
    radps_to_rpm, rpm_to_radps, self_propulsion_rpm, InitialCondition, PlantConfig,
    PlantConfigError, FIN_HARDWARE_LIMIT_DEG, MAX_RK4_SUBSTEP_S, MIN_SUBSTEPS_PER_TIME_CONSTANT,
    MIN_TURNING_RADIUS_M,
};
pub use process::{ClockMode, PlantProcessConfig, ProcessConfigError, ResumePoint};
pub use world::{validate_obstacles, WorldError, WorldObstacle};

#[cfg(test)]
mod tests;
