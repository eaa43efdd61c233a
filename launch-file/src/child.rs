//! What each child of a run is started with ([`child_config`]): its part of the launch file,
//! with the run's context ([`RunContext`]) and, for a child started again, where the run
//! stands ([`Restart`]), as TOML on standard input.

use crate::LaunchFile;
use auv_logger::LoggerProcessConfig;
use auv_stage_config::autopilot::AutopilotProcessConfig;
use auv_stage_config::plant::{
    ClockMode, InitialCondition, PlantProcessConfig, ResumePoint, WorldObstacle,
};
use auv_vocabulary::log_metadata;
use ipc_types::ProcessKind;
use std::collections::BTreeMap;
use std::path::Path;

/// How a child is started again after it died.
#[derive(Debug, Clone, Default)]
pub struct Restart {
    /// For the plant: where the run stands.
    pub resume: Option<ResumePoint>,
    /// For the logger: the file to go on in.
    pub log_path: Option<std::path::PathBuf>,
}

/// What every child's configuration in a run is made from.
#[derive(Debug, Clone, Copy)]
pub struct RunContext<'a> {
    pub launch: &'a LaunchFile,
    /// The run's id.
    pub run: &'a str,
    /// The logger's first file.
    pub log_path: &'a Path,
    /// The launch file, and its text, for the log's metadata.
    pub launch_path: &'a Path,
    pub launch_text: &'a str,
    /// The machine the children are placed on.
    pub machine: &'a crate::Machine,
}

/// The configuration text of `process` in a run (`restart`: when it is started again).
pub fn child_config(
    context: &RunContext,
    process: ProcessKind,
    restart: &Restart,
) -> Result<String, String> {
    let RunContext {
        launch,
        run,
        log_path,
        launch_path,
        launch_text,
        machine,
    } = *context;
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
        resume: restart.resume.clone(),
    };
    let autopilot = AutopilotProcessConfig {
        control_period_s: period_s,
        autopilot: launch.autopilot.clone(),
    };
    let clock = match launch.mission.clock {
        ClockMode::Lockstep => "lockstep",
        ClockMode::Realtime => "realtime",
    };
    let setup = serde_json::to_string(&launch.run_setup())
        .map_err(|e| format!("writing the run's setup: {e}"))?;
    let metadata: BTreeMap<String, String> = [
        (log_metadata::RUN_ID, run.to_string()),
        (log_metadata::MISSION, launch.mission.name.clone()),
        (log_metadata::CLOCK, clock.to_string()),
        (
            log_metadata::FRAMES,
            auv_logger::scene::FRAMES_NOTE.to_string(),
        ),
        (log_metadata::LAUNCH_FILE, launch_path.display().to_string()),
        (log_metadata::LAUNCH_TEXT, launch_text.to_string()),
        (log_metadata::RUN_SETUP, setup),
    ]
    .into_iter()
    .map(|(key, value)| (key.to_string(), value))
    .collect();
    let logger = LoggerProcessConfig {
        path: restart
            .log_path
            .clone()
            .unwrap_or_else(|| log_path.to_path_buf()),
        flush_interval_s: LoggerProcessConfig::DEFAULT_FLUSH_INTERVAL_S,
        flush_interval_sim_s: LoggerProcessConfig::DEFAULT_FLUSH_INTERVAL_SIM_S,
        scene: Some(auv_logger::scene::SceneConfig::new(
            period_s,
            launch.planner.waypoints_m.clone(),
            launch.planner.acceptance_radius_m,
            launch.planner.vehicle_radius_m,
            launch.planner.avoidance_radius_m,
        )),
        log_clock: match launch.mission.clock {
            ClockMode::Lockstep => auv_logger::time::LogClock::Simulation,
            ClockMode::Realtime => auv_logger::time::LogClock::Wall,
        },
        metadata,
    };
    let settings = auv_os::ProcessSettings {
        os: launch
            .realtime
            .placed(process, machine, launch.mission.clock),
        input_timeout_s: match launch.mission.clock {
            ClockMode::Lockstep => LOCKSTEP_INPUT_TIMEOUT_S,
            ClockMode::Realtime => REALTIME_INPUT_TIMEOUT_SHARE * period_s,
        },
        delivery: match launch.mission.clock {
            ClockMode::Lockstep => auv_os::Delivery::Wait,
            ClockMode::Realtime => auv_os::Delivery::Drop,
        },
        faults: injected_faults(launch, process),
        cycle_period_s: match launch.mission.clock {
            ClockMode::Lockstep => 0.0,
            ClockMode::Realtime => period_s,
        },
        poll_interval_s: match process {
            ProcessKind::Logger | ProcessKind::Supervisor => observer_poll_interval_s(launch),
            _ => 0.0,
        },
    };
    let value = match process {
        ProcessKind::Plant => toml::Value::try_from(&plant),
        ProcessKind::Sonar => toml::Value::try_from(&launch.sonar),
        ProcessKind::Planner => toml::Value::try_from(launch.planner_config()),
        ProcessKind::Autopilot => toml::Value::try_from(&autopilot),
        ProcessKind::Logger | ProcessKind::Supervisor => toml::Value::try_from(&logger),
    };
    let text = value.and_then(|value| {
        let mut table = match value {
            toml::Value::Table(t) => t,
            other => {
                let mut t = toml::Table::new();
                t.insert("value".into(), other);
                t
            }
        };
        table.insert(
            auv_os::PROCESS_TABLE.to_string(),
            toml::Value::try_from(&settings)?,
        );
        toml::to_string(&table)
    });
    text.map_err(|e| format!("writing the {} configuration: {e}", process.name()))
}

/// The faults of the launch file that `process` injects into itself.
pub fn injected_faults(launch: &LaunchFile, process: ProcessKind) -> Vec<auv_os::InjectedFault> {
    use crate::FaultKind;
    use auv_os::FaultEffect;
    let period_s = launch.control_period_s();
    let cycle = |t: f64| (t / period_s).round() as u64;
    launch
        .faults
        .iter()
        .filter(|f| f.process.kind() == process)
        .filter_map(|f| {
            let effect = match f.kind {
                FaultKind::Slow => FaultEffect::Slow {
                    latency_s: f.latency_s,
                },
                FaultKind::Corrupt => FaultEffect::Corrupt { value: f.value },
                FaultKind::Drop => FaultEffect::Drop,
                FaultKind::Kill | FaultKind::Hang => return None,
            };
            Some(auv_os::InjectedFault {
                from_cycle: cycle(f.at_s),
                until_cycle: cycle(f.at_s + f.duration_s).max(cycle(f.at_s) + 1),
                effect,
            })
        })
        .collect()
}

/// In lockstep a stage waits this long for its second input before it holds the last good one,
/// s: only a fault takes that long.
const LOCKSTEP_INPUT_TIMEOUT_S: f64 = 2.0;
/// In real time a stage waits this share of the control period for its second input.
const REALTIME_INPUT_TIMEOUT_SHARE: f64 = 0.3;

/// How often the observers of a run (the logger and the supervisor) read their inputs, s. They
/// are never woken by a sample, so a publish wakes only the stages that compute from it. In
/// lockstep a cycle takes tens of microseconds: a millisecond holds a few dozen cycles, inside
/// a reader's buffer, and an observer that finds a backlog reads on at once
/// (`auv_runtime::observer_behind`; a fixed poll every 200 µs made the observers of a debug
/// build poll without pause). In real time a quarter of the
/// control period, so every cycle is checked within two periods, but at least a millisecond.
pub fn observer_poll_interval_s(launch: &LaunchFile) -> f64 {
    match launch.mission.clock {
        ClockMode::Lockstep => OBSERVER_POLL_MIN_S,
        ClockMode::Realtime => {
            (launch.control_period_s() * OBSERVER_POLL_PERIOD_SHARE).max(OBSERVER_POLL_MIN_S)
        }
    }
}

const OBSERVER_POLL_MIN_S: f64 = 0.001;
const OBSERVER_POLL_PERIOD_SHARE: f64 = 0.25;
