//! `auv-sonar`: the obstacle estimator process. Reads [`NavState`] and [`ObstacleTruth`] of each
//! cycle, runs [`auv_sonar::Sonar`] with the vehicle's position, yaw and pitch, and publishes
//! [`ObstacleTracks`] with each track's status, covariance and age; its configuration is the
//! launch file's `[sonar]` section on standard input. What the estimator refuses (bad truth,
//! pose, time, detections, diverged tracks) is logged as a warning whenever the counts change;
//! the sample has no field for it yet.

use auv_sonar::{SonarConfig, SonarStage};
use ipc_types::{NavState, ObstacleTracks, ObstacleTruth, ProcessKind};
use std::process::ExitCode;

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Sonar, |node, config: SonarConfig| {
        let mut stage = SonarStage::new(config)?;
        auv_runtime::run_stage::<NavState, ObstacleTruth, ObstacleTracks>(node, |nav, truth| {
            let tracks = stage.step(nav, truth);
            if let Some(rejected) = stage.new_rejections() {
                tracing::warn!(
                    cycle = nav.header.cycle,
                    truth_entries = rejected.truth_entries,
                    detections = rejected.detections,
                    vehicle_states = rejected.vehicle_states,
                    times = rejected.times,
                    diverged_tracks = rejected.diverged_tracks,
                    track_limit = rejected.track_limit,
                    "sonar refused input (counts since start)"
                );
            }
            tracks
        })?;
        Ok(())
    })
}
