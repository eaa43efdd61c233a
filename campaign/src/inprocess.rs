//! Flying a run inside the campaign's own process: [`fly`] steps the plant, the sonar, the
//! planner and the autopilot of one lockstep run in the order the run's processes take them,
//! with the configurations the supervisor would hand them, and measures it with the
//! supervisor's own [`Metrics`].
//!
//! It is the tuning path (`auv campaign --in-process`): thousands of encounters in minutes,
//! where a real run pays for six processes, shared memory and a log. It is not the real
//! path: no process, no deadline, no fault, no log, so a run with faults, a real-time clock or
//! anything else only the processes can do is refused. The workspace's campaign test flies a
//! campaign both ways and requires the same result for every run.

use auv_analysis::{Metrics, Summary};
use auv_autopilot::{AutopilotProcessConfig, AutopilotStage};
use auv_launch::child::{child_config, Restart, RunContext};
use auv_launch::LaunchFile;
use auv_launch::Machine;
use auv_planner::{PlannerConfig, PlannerStage};
use auv_plant::{ClockMode, PlantProcessConfig, PlantStage};
use auv_runtime::RunId;
use auv_sonar::{SonarConfig, SonarStage};
use ipc_types::{end_reason, ProcessKind};
use std::path::Path;

/// Why a run cannot be flown in-process.
#[derive(Debug, thiserror::Error)]
pub enum InProcessError {
    #[error("{0}")]
    Launch(String),
    #[error("the {process} configuration: {reason}")]
    Config {
        process: &'static str,
        reason: String,
    },
    #[error("in-process runs are lockstep only: the launch file asks for a real-time clock")]
    Realtime,
    #[error("in-process runs have no processes to inject faults into: the launch file has {0}")]
    Faults(usize),
    #[error("{stage}: {reason}")]
    Step { stage: &'static str, reason: String },
}

/// The configuration the supervisor would give `process` in `context`.
fn config<C: serde::de::DeserializeOwned>(
    context: &RunContext,
    process: ProcessKind,
) -> Result<C, InProcessError> {
    let bad = |reason: String| InProcessError::Config {
        process: process.name(),
        reason,
    };
    let text = child_config(context, process, &Restart::default()).map_err(bad)?;
    auv_runtime::parse_config::<C>(&text)
        .map(|(c, _)| c)
        .map_err(|e| bad(e.to_string()))
}

/// Maps a stage's error to [`InProcessError::Step`].
fn step_error<E: std::fmt::Display>(stage: &'static str) -> impl Fn(E) -> InProcessError {
    move |e| InProcessError::Step {
        stage,
        reason: e.to_string(),
    }
}

/// Flies the launch file `text` (read as if from `path`) to its end in lockstep: the exit
/// code `auv run` would give (complete, collision, waypoint missed, time limit) and the
/// run's summary.
pub fn fly(path: &Path, text: &str) -> Result<(i32, Summary), InProcessError> {
    let launch =
        LaunchFile::parse(path, text).map_err(|e| InProcessError::Launch(e.to_string()))?;
    if launch.mission.clock != ClockMode::Lockstep {
        return Err(InProcessError::Realtime);
    }
    if !launch.faults.is_empty() {
        return Err(InProcessError::Faults(launch.faults.len()));
    }
    // One context for the four configurations, as the supervisor has one per run.
    let run = RunId::new("inprocess").map_err(|e| InProcessError::Config {
        process: ProcessKind::Supervisor.name(),
        reason: e.to_string(),
    })?;
    let machine = Machine::this();
    let context = RunContext {
        launch: &launch,
        run: run.as_str(),
        log_path: Path::new("inprocess.mcap"),
        launch_path: path,
        launch_text: "",
        machine: &machine,
    };
    let plant_config: PlantProcessConfig = config(&context, ProcessKind::Plant)?;
    let sonar_config: SonarConfig = config(&context, ProcessKind::Sonar)?;
    let planner_config: PlannerConfig = config(&context, ProcessKind::Planner)?;
    let autopilot_config: AutopilotProcessConfig = config(&context, ProcessKind::Autopilot)?;
    let mut plant = PlantStage::new(&plant_config).map_err(step_error("plant"))?;
    let mut sonar = SonarStage::new(sonar_config).map_err(step_error("sonar"))?;
    let mut planner = PlannerStage::new(planner_config).map_err(step_error("planner"))?;
    let mut autopilot = AutopilotStage::new(autopilot_config).map_err(step_error("autopilot"))?;
    let mut metrics = Metrics::new(launch.metrics_setup());
    let mut code = i32::from(auv_supervisor::EXIT_TIME_LIMIT);
    for cycle in plant.first_cycle()..plant.end_cycle() {
        let nav = plant.nav(cycle);
        let truth = plant.truth(cycle);
        let tracks = sonar.step(&nav, &truth);
        let guidance = planner.step(&nav, &tracks);
        let (fins, _) = autopilot.step(&nav, &guidance);
        metrics.observe(&nav, &truth, Some(&guidance), Some(&fins));
        metrics.observe_tracks(&truth, &tracks);
        match plant
            .advance(cycle, Some(&fins))
            .map_err(step_error("plant"))?
            .end_reason
        {
            end_reason::MISSION_COMPLETE => code = i32::from(auv_supervisor::EXIT_COMPLETE),
            end_reason::WAYPOINT_MISSED => code = i32::from(auv_supervisor::EXIT_WAYPOINT_MISSED),
            _ => continue,
        }
        break;
    }
    let summary = metrics.summary();
    if summary.collision {
        code = i32::from(auv_supervisor::EXIT_COLLISION);
    }
    Ok((code, summary))
}
