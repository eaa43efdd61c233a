//! `auv-planner`: the guidance process. Reads [`NavState`] and [`ObstacleTracks`] of each cycle,
//! runs [`auv_planner::Planner`] and publishes [`Guidance`]: the heading and pitch commands and
//! the forces that explain them. Its configuration is the launch file's `[planner]` section on
//! standard input. It never sees the obstacle truth, only tracks.

use auv_planner::{PlannerConfig, PlannerStage};
use ipc_types::{Guidance, NavState, ObstacleTracks, ProcessKind};
use std::process::ExitCode;

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Planner, |node, config: PlannerConfig| {
        let mut stage = PlannerStage::new(config)?;
        auv_runtime::run_stage::<NavState, ObstacleTracks, Guidance>(node, |nav, tracks| {
            stage.step(nav, tracks)
        })?;
        Ok(())
    })
}
