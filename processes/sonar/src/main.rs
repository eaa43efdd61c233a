//! `auv-sonar`: the obstacle estimator process. Reads [`NavState`] and [`ObstacleTruth`] of each
//! cycle, runs [`auv_sonar::Sonar`] with the vehicle's position, yaw and pitch, and publishes
//! [`ObstacleTracks`] with each track's status, covariance and age; its configuration is the
//! launch file's `[sonar]` section on standard input. What the estimator refuses (bad truth,
//! pose, time, detections, diverged tracks) is logged as a warning whenever the counts change;
//! the sample has no field for it yet.

use auv_sonar::{RejectCounts, Sonar, SonarConfig, TrackStatus, TruthObstacle, VehiclePose};
use ipc_types::{
    track_status, Header, NavState, ObstacleTracks, ObstacleTruth, ProcessKind, Track,
    MAX_OBSTACLES,
};
use nalgebra::Vector3;
use std::process::ExitCode;

fn status_code(status: TrackStatus) -> u32 {
    match status {
        TrackStatus::Tentative => track_status::TENTATIVE,
        TrackStatus::Confirmed => track_status::CONFIRMED,
        TrackStatus::Coasting => track_status::COASTING,
    }
}

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Sonar, |node, config: SonarConfig| {
        let mut sonar = Sonar::new(config)?;
        let mut reported = RejectCounts::default();
        let mut world: Vec<TruthObstacle> = Vec::with_capacity(MAX_OBSTACLES);
        auv_runtime::run_stage::<NavState, ObstacleTruth, ObstacleTracks>(node, |nav, truth| {
            world.clear();
            world.extend(truth.active().iter().map(|o| TruthObstacle {
                id: o.id,
                position_m: Vector3::from(o.position_m),
                velocity_mps: Vector3::from(o.velocity_mps),
                radius_m: o.radius_m,
            }));
            let pose = VehiclePose {
                position_m: Vector3::from(nav.position_m),
                yaw_rad: nav.euler_rad[2],
                pitch_rad: nav.euler_rad[1],
            };
            let estimates = sonar.update(nav.header.sim_time_s, &pose, &world, MAX_OBSTACLES);
            let rejected = sonar.rejected();
            if rejected != reported {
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
                reported = rejected;
            }
            let mut tracks = ObstacleTracks {
                header: Header::new(nav.header.cycle, nav.header.sim_time_s),
                count: estimates.len().min(MAX_OBSTACLES) as u32,
                ..ObstacleTracks::default()
            };
            for (slot, estimate) in tracks.tracks.iter_mut().zip(&estimates) {
                *slot = Track {
                    id: estimate.id,
                    status: status_code(estimate.status),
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
