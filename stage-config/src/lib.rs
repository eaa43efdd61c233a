//! The configuration of each stage of the stack as data: [`plant::PlantConfig`],
//! [`sonar::SonarConfig`], [`planner::PlannerConfig`] and [`autopilot::AutopilotConfig`], with
//! what each process is started with, their defaults and their validation.
//!
//! A launch file is read and checked through these types alone, so whoever only reads or writes
//! a configuration (the launch crate, replay, campaigns) does not link the plant model, the
//! estimator, the fuzzy engine or the control loops. Each stage library re-exports its part and
//! builds its computation from it; every check a user's value meets is made here, once.

pub mod autopilot;
pub mod planner;
pub mod plant;
pub mod sonar;
