//! `auv-sonar`: the obstacle estimator process. Reads [`NavState`] and [`ObstacleTruth`] of each
//! cycle, runs [`auv_sonar::Sonar`] and publishes [`ObstacleTracks`]; its configuration is the
//! launch file's `[sonar]` section on standard input.

use auv_sonar::{Sonar, SonarConfig, TruthObstacle};
use ipc_types::{
    track_status, Header, NavState, ObstacleTracks, ObstacleTruth, ProcessKind, Track,
    MAX_OBSTACLES,
};
use nalgebra::Vector3;
use std::process::ExitCode;

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Sonar, |node, config: SonarConfig| {
        let mut sonar = Sonar::new(config)?;
        auv_runtime::run_stage::<NavState, ObstacleTruth, ObstacleTracks>(node, |nav, truth| {
            let world: Vec<TruthObstacle> = truth
                .active()
                .iter()
                .map(|o| TruthObstacle {
                    id: o.id,
                    position_m: Vector3::from(o.position_m),
                    velocity_mps: Vector3::from(o.velocity_mps),
                    radius_m: o.radius_m,
                })
                .collect();
            let estimates = sonar.update(
                nav.header.sim_time_s,
                &Vector3::from(nav.position_m),
                &world,
                MAX_OBSTACLES,
            );
            let mut tracks = ObstacleTracks {
                header: Header::new(nav.header.cycle, nav.header.sim_time_s),
                count: estimates.len() as u32,
                ..ObstacleTracks::default()
            };
            for (slot, estimate) in tracks.tracks.iter_mut().zip(&estimates) {
                *slot = Track {
                    id: estimate.id,
                    status: track_status::CONFIRMED,
                    position_m: estimate.position_m.into(),
                    velocity_mps: estimate.velocity_mps.into(),
                    radius_m: estimate.radius_m,
                    age_s: estimate.age_s,
                    covariance: estimate.covariance,
                };
            }
            tracks
        })?;
        Ok(())
    })
}
