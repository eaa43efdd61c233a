//! The planner as a stage of the control loop: samples in, a guidance sample out.

use crate::{Guidance as PlannerGuidance, VehicleInput};
use crate::{Guide, MissionStatus, ObstacleInput, Planner, PlannerConfig, PlannerConfigError};
use ipc_types::{
    algorithm, mission_status, track_status, Guidance, Header, NavState, ObstacleTracks, Track,
    MAX_OBSTACLES,
};
use nalgebra::Vector3;

/// The planner process's computation: [`Planner::step`] on the vehicle state and the
/// confirmed and coasting tracks of one cycle, written into a [`Guidance`] sample. No
/// allocation per cycle.
pub struct PlannerStage {
    planner: Planner,
    algorithm_code: u32,
    obstacles: Vec<ObstacleInput>,
}

impl PlannerStage {
    pub fn new(config: PlannerConfig) -> Result<PlannerStage, PlannerConfigError> {
        let planner = Planner::new(config)?;
        let algorithm_code = match planner.algorithm() {
            Guide::Vff(_) => algorithm::VFF,
            Guide::Mvff(_) => algorithm::MVFF,
        };
        Ok(PlannerStage {
            planner,
            algorithm_code,
            obstacles: Vec::with_capacity(MAX_OBSTACLES),
        })
    }

    /// The guidance of the cycle of `nav`. Tentative tracks are not acted on.
    pub fn step(&mut self, nav: &NavState, tracks: &ObstacleTracks) -> Guidance {
        let vehicle = VehicleInput {
            position_m: Vector3::from(nav.position_m),
            velocity_mps: Vector3::from(nav.velocity_ned_mps),
            yaw_rad: nav.euler_rad[2],
            pitch_rad: nav.euler_rad[1],
        };
        self.obstacles.clear();
        self.obstacles.extend(
            tracks
                .active()
                .iter()
                .filter(|t| t.status != track_status::TENTATIVE)
                .map(obstacle_input),
        );
        let guidance = self.planner.step(&vehicle, &self.obstacles);
        to_sample(
            Header::new(nav.header.cycle, nav.header.sim_time_s),
            self.algorithm_code,
            &guidance,
        )
    }
}

/// What the planner knows of the obstacle of `track`.
pub fn obstacle_input(track: &Track) -> ObstacleInput {
    ObstacleInput {
        id: track.id,
        position_m: Vector3::from(track.position_m),
        velocity_mps: Vector3::from(track.velocity_mps),
        radius_m: track.radius_m,
        velocity_std_mps: velocity_std_mps(&track.covariance),
    }
}

/// The square root of the largest eigenvalue of the velocity block of a track's covariance
/// (its last three rows and columns), m/s: the standard deviation of the velocity along its
/// least certain direction. A block that is not finite gives NaN (the planner then ignores
/// the obstacle and counts it).
fn velocity_std_mps(covariance: &[[f64; 6]; 6]) -> f64 {
    let block = nalgebra::Matrix3::from_fn(|i, j| covariance[3 + i][3 + j]);
    if !block.iter().all(|v| v.is_finite()) {
        return f64::NAN;
    }
    let symmetric = (block + block.transpose()) * 0.5;
    let largest = symmetric.symmetric_eigenvalues().max();
    largest.max(0.0).sqrt()
}

fn to_sample(header: Header, algorithm_code: u32, g: &PlannerGuidance) -> Guidance {
    let mut sample = Guidance {
        header,
        algorithm: algorithm_code,
        status: match g.status {
            MissionStatus::Running => mission_status::RUNNING,
            MissionStatus::Complete => mission_status::COMPLETE,
            MissionStatus::Missed => mission_status::MISSED,
        },
        target_waypoint: g.target_waypoint_index as u32,
        obstacle_count: g.obstacle_count.min(MAX_OBSTACLES) as u32,
        heading_cmd_rad: g.heading_cmd_rad,
        pitch_cmd_rad: g.pitch_cmd_rad,
        alpha: [g.alpha.horizontal, g.alpha.vertical],
        beta: [g.beta.horizontal, g.beta.vertical],
        force_attract: g.forces.attract.into(),
        force_track: g.forces.track.into(),
        force_repulse: g.forces.repulse.into(),
        resultant: g.forces.resultant.into(),
        cross_track_m: g.track.cross_track_error_m,
        distance_to_waypoint_m: g.track.distance_to_target_m,
        rejected_inputs: (g.obstacles_invalid + g.obstacles_over_capacity) as u32
            + u32::from(g.vehicle_input_rejected),
        layers: g.layers,
        misses: g.misses,
        ..Guidance::default()
    };
    for (i, term) in g.active_obstacles().iter().enumerate().take(MAX_OBSTACLES) {
        sample.gamma_horizontal[i] = term.gamma.horizontal;
        sample.gamma_vertical[i] = term.gamma.vertical;
        sample.gamma_track_ids[i] = term.geometry.id;
        sample.obstacle_distance_m[i] = term.geometry.d_rel_m;
    }
    sample
}
