//! What each child is started with: its part of the launch file, as TOML on standard input.

use crate::launch::LaunchFile;
use auv_autopilot::AutopilotProcessConfig;
use auv_logger::LoggerProcessConfig;
use auv_plant::{ClockMode, InitialCondition, PlantProcessConfig, WorldObstacle};
use auv_runtime::RunId;
use ipc_types::ProcessKind;
use std::collections::BTreeMap;
use std::path::Path;

/// The configuration text of every child of a run.
pub fn child_configs(
    launch: &LaunchFile,
    run: &RunId,
    log_path: &Path,
    launch_path: &Path,
    launch_text: &str,
) -> Result<BTreeMap<ProcessKind, String>, String> {
    let period_s = launch.control_period_s();
    let plant = PlantProcessConfig {
        control_period_s: period_s,
        time_limit_s: launch.mission.time_limit_s,
        initial: InitialCondition {
            position_m: launch.vehicle.position_m,
            yaw_rad: launch.vehicle.heading_deg.to_radians(),
            pitch_rad: launch.vehicle.pitch_deg.to_radians(),
            speed_mps: launch.plant.surge_speed_mps,
        },
        plant: launch.plant.clone(),
        obstacles: launch
            .obstacles
            .iter()
            .map(|o| WorldObstacle {
                id: o.id,
                position_m: o.position_m,
                velocity_mps: o.velocity_mps,
                radius_m: o.radius_m,
            })
            .collect(),
        clock: launch.mission.clock,
        fin_deadline_s: launch.deadlines.budgets(period_s).end_to_end_ns as f64 / 1e9,
        fin_hold_timeout_s: launch.deadlines.fin_hold_timeout_s,
    };
    let autopilot = AutopilotProcessConfig {
        control_period_s: period_s,
        autopilot: launch.autopilot.clone(),
    };
    let mut metadata = BTreeMap::new();
    metadata.insert("run_id".to_string(), run.to_string());
    metadata.insert("mission".to_string(), launch.mission.name.clone());
    let clock = match launch.mission.clock {
        ClockMode::Lockstep => "lockstep",
        ClockMode::Realtime => "realtime",
    };
    metadata.insert("clock".to_string(), clock.to_string());
    metadata.insert(
        "time".to_string(),
        "log and publish times are simulation time since the start of the mission; in real time \
         it runs with the wall clock, which header.publish_ns stamps (CLOCK_MONOTONIC)"
            .to_string(),
    );
    metadata.insert("launch_file".to_string(), launch_path.display().to_string());
    metadata.insert("launch_text".to_string(), launch_text.to_string());
    let logger = LoggerProcessConfig {
        path: log_path.to_path_buf(),
        flush_interval_s: LoggerProcessConfig::DEFAULT_FLUSH_INTERVAL_S,
        metadata,
    };
    let text = |what: &str, r: Result<String, toml::ser::Error>| {
        r.map_err(|e| format!("writing the {what} configuration: {e}"))
    };
    let mut configs = BTreeMap::new();
    configs.insert(ProcessKind::Plant, text("plant", toml::to_string(&plant))?);
    configs.insert(
        ProcessKind::Sonar,
        text("sonar", toml::to_string(&launch.sonar))?,
    );
    configs.insert(
        ProcessKind::Planner,
        text("planner", toml::to_string(&launch.planner))?,
    );
    configs.insert(
        ProcessKind::Autopilot,
        text("autopilot", toml::to_string(&autopilot))?,
    );
    configs.insert(
        ProcessKind::Logger,
        text("logger", toml::to_string(&logger))?,
    );
    Ok(configs)
}
