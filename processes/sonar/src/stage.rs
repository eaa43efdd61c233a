//! The sonar as a stage of the control loop: samples in, a track sample out.

use crate::VehiclePose;
use crate::{RejectCounts, Sonar, SonarConfig, SonarConfigError, TrackStatus, TruthObstacle};
use ipc_types::{
    track_status, Header, NavState, ObstacleTracks, ObstacleTruth, Track, MAX_OBSTACLES,
};
use nalgebra::Vector3;

/// The sonar process's computation: [`Sonar::update`] on the vehicle pose and the obstacle
/// truth of one cycle, written into an [`ObstacleTracks`] sample. No allocation per cycle.
pub struct SonarStage {
    sonar: Sonar,
    world: Vec<TruthObstacle>,
    reported: RejectCounts,
}

impl SonarStage {
    pub fn new(config: SonarConfig) -> Result<SonarStage, SonarConfigError> {
        Ok(SonarStage {
            sonar: Sonar::new(config)?,
            world: Vec::with_capacity(MAX_OBSTACLES),
            reported: RejectCounts::default(),
        })
    }

    /// The tracks of the cycle of `nav`.
    pub fn step(&mut self, nav: &NavState, truth: &ObstacleTruth) -> ObstacleTracks {
        self.world.clear();
        self.world
            .extend(truth.active().iter().map(|o| TruthObstacle {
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
        let estimates = self
            .sonar
            .update(nav.header.sim_time_s, &pose, &self.world, MAX_OBSTACLES);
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
    }

    /// The refusal counts since the start, when they changed since the last call.
    pub fn new_rejections(&mut self) -> Option<RejectCounts> {
        let rejected = self.sonar.rejected();
        (rejected != self.reported).then(|| {
            self.reported = rejected;
            rejected
        })
    }
}

fn status_code(status: TrackStatus) -> u32 {
    match status {
        TrackStatus::Tentative => track_status::TENTATIVE,
        TrackStatus::Confirmed => track_status::CONFIRMED,
        TrackStatus::Coasting => track_status::COASTING,
    }
}
