//! `auv-planner`: the guidance process. Reads [`NavState`] and [`ObstacleTracks`] of each cycle,
//! runs [`auv_planner::Planner`] and publishes [`Guidance`]: the heading and pitch commands and
//! the forces that explain them. Its configuration is the launch file's `[planner]` section on
//! standard input. It never sees the obstacle truth, only tracks.

use auv_planner::{Guide, MissionStatus, ObstacleInput, Planner, PlannerConfig, VehicleInput};
use ipc_types::{
    algorithm, mission_status, track_status, Guidance, Header, NavState, ObstacleTracks,
    ProcessKind, MAX_OBSTACLES,
};
use nalgebra::Vector3;
use std::process::ExitCode;

/// The IPC code of the algorithm in use.
fn algorithm_code(guide: &Guide) -> u32 {
    match guide {
        Guide::Vff(_) => algorithm::VFF,
        Guide::Mvff(_) => algorithm::MVFF,
    }
}

/// The sample of one planner step of the algorithm `algorithm_code`.
fn to_sample(header: Header, algorithm_code: u32, g: &auv_planner::Guidance) -> Guidance {
    let mut sample = Guidance {
        header,
        algorithm: algorithm_code,
        status: match g.status {
            MissionStatus::Running => mission_status::RUNNING,
            MissionStatus::Complete => mission_status::COMPLETE,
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

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Planner, |node, config: PlannerConfig| {
        let mut planner = Planner::new(config)?;
        let code = algorithm_code(planner.algorithm());
        let mut obstacles = Vec::with_capacity(MAX_OBSTACLES);
        auv_runtime::run_stage::<NavState, ObstacleTracks, Guidance>(node, |nav, tracks| {
            let vehicle = VehicleInput {
                position_m: Vector3::from(nav.position_m),
                velocity_mps: Vector3::from(nav.velocity_ned_mps),
                yaw_rad: nav.euler_rad[2],
                pitch_rad: nav.euler_rad[1],
            };
            obstacles.clear();
            obstacles.extend(
                tracks
                    .active()
                    .iter()
                    .filter(|t| t.status != track_status::TENTATIVE)
                    .map(|t| ObstacleInput {
                        id: t.id,
                        position_m: Vector3::from(t.position_m),
                        velocity_mps: Vector3::from(t.velocity_mps),
                        radius_m: t.radius_m,
                    }),
            );
            let guidance = planner.step(&vehicle, &obstacles);
            to_sample(
                Header::new(nav.header.cycle, nav.header.sim_time_s),
                code,
                &guidance,
            )
        })?;
        Ok(())
    })
}
