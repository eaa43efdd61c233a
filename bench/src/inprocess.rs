//! The control loop of a run in one process, without IPC: the same library calls the five
//! processes make each cycle, in the same order, on the configurations the supervisor would
//! give them, with every sample logged into an MCAP file as the logger writes it, the 3D scene
//! included. What the
//! stack costs beyond this is the cost of being six processes.

use auv_autopilot::{AutopilotProcessConfig, AutopilotStage};
use auv_launch::child::{child_config, Restart, RunContext};
use auv_launch::LaunchFile;
use auv_logger::scene::Scene;
use auv_logger::{ChannelId, LoggerProcessConfig, McapSink, SceneLog};
use auv_planner::{PlannerConfig, PlannerStage};
use auv_plant::{PlantProcessConfig, PlantStage};
use auv_runtime::{monotonic_ns, RunId};
use auv_sonar::{SonarConfig, SonarStage};
use ipc_types::{
    end_reason, FinCommand, Guidance, Header, NavState, ObstacleTracks, ObstacleTruth, ProcessKind,
    StageTiming, Topic,
};
use std::io::{Seek, Write};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum InProcessError {
    #[error("configuration of the {0}: {1}")]
    Config(&'static str, String),
    #[error("plant: {0}")]
    Plant(String),
    #[error("log: {0}")]
    Log(#[from] auv_logger::LogError),
}

/// What one in-process run produced.
#[derive(Debug, Clone, Default)]
pub struct InProcessRun {
    /// Cycles computed.
    pub cycles: u64,
    /// Simulation time covered, s.
    pub sim_time_s: f64,
    /// Wall time of the loop, ns.
    pub wall_ns: u64,
    /// Samples written to the log.
    pub samples_logged: u64,
    /// How the run ended (one of `ipc_types::end_reason`).
    pub end_reason: u32,
}

fn config<C: serde::de::DeserializeOwned>(
    launch: &LaunchFile,
    launch_path: &Path,
    process: ProcessKind,
) -> Result<C, InProcessError> {
    let run = RunId::new("inprocess")
        .map_err(|e| InProcessError::Config(process.name(), e.to_string()))?;
    let machine = auv_launch::Machine::this();
    let context = RunContext {
        launch,
        run: run.as_str(),
        log_path: Path::new("unused.mcap"),
        launch_path,
        launch_text: "",
        machine: &machine,
    };
    let text = child_config(&context, process, &Restart::default())
        .map_err(|e| InProcessError::Config(process.name(), e))?;
    auv_runtime::parse_config::<C>(&text)
        .map(|(config, _)| config)
        .map_err(|e| InProcessError::Config(process.name(), e))
}

struct Channels {
    nav: ChannelId,
    truth: ChannelId,
    tracks: ChannelId,
    guidance: ChannelId,
    fins: ChannelId,
    timing: [ChannelId; 4],
}

const TIMED: [ProcessKind; 4] = [
    ProcessKind::Plant,
    ProcessKind::Sonar,
    ProcessKind::Planner,
    ProcessKind::Autopilot,
];

/// Runs `launch` to its end in this process, logging every sample into `sink`, and calls
/// `each` with the samples of every cycle (tests compare them with a multi-process run).
pub fn run_in_process<W: Write + Seek>(
    launch: &LaunchFile,
    launch_path: &Path,
    sink: &mut McapSink<W>,
    mut each: impl FnMut(&NavState, &ObstacleTracks, &Guidance, &FinCommand),
) -> Result<InProcessRun, InProcessError> {
    let plant_config: PlantProcessConfig = config(launch, launch_path, ProcessKind::Plant)?;
    let sonar_config: SonarConfig = config(launch, launch_path, ProcessKind::Sonar)?;
    let planner_config: PlannerConfig = config(launch, launch_path, ProcessKind::Planner)?;
    let autopilot_config: AutopilotProcessConfig =
        config(launch, launch_path, ProcessKind::Autopilot)?;
    let logger_config: LoggerProcessConfig = config(launch, launch_path, ProcessKind::Logger)?;
    let mut plant =
        PlantStage::new(&plant_config).map_err(|e| InProcessError::Plant(e.to_string()))?;
    let mut sonar = SonarStage::new(sonar_config)
        .map_err(|e| InProcessError::Config("sonar", e.to_string()))?;
    let mut planner = PlannerStage::new(planner_config)
        .map_err(|e| InProcessError::Config("planner", e.to_string()))?;
    let mut autopilot = AutopilotStage::new(autopilot_config)
        .map_err(|e| InProcessError::Config("autopilot", e.to_string()))?;
    let channels = Channels {
        nav: sink.add_json_topic_for::<NavState>(&NavState::service_name(ProcessKind::Plant))?,
        truth: sink.add_json_topic_for::<ObstacleTruth>(&ObstacleTruth::service_name(
            ProcessKind::Plant,
        ))?,
        tracks: sink.add_json_topic_for::<ObstacleTracks>(&ObstacleTracks::service_name(
            ProcessKind::Sonar,
        ))?,
        guidance: sink
            .add_json_topic_for::<Guidance>(&Guidance::service_name(ProcessKind::Planner))?,
        fins: sink
            .add_json_topic_for::<FinCommand>(&FinCommand::service_name(ProcessKind::Autopilot))?,
        timing: [
            sink.add_json_topic_for::<StageTiming>(&StageTiming::service_name(TIMED[0]))?,
            sink.add_json_topic_for::<StageTiming>(&StageTiming::service_name(TIMED[1]))?,
            sink.add_json_topic_for::<StageTiming>(&StageTiming::service_name(TIMED[2]))?,
            sink.add_json_topic_for::<StageTiming>(&StageTiming::service_name(TIMED[3]))?,
        ],
    };
    let mut scene = match logger_config.scene {
        Some(c) => Some(SceneLog::open(
            sink,
            Scene::new(c, auv_logger::time::TimeBase::Simulation)
                .map_err(|e| InProcessError::Config("logger", e.to_string()))?,
        )?),
        None => None,
    };
    let period = plant_config.control_period_s;
    let start = monotonic_ns();
    let mut run = InProcessRun::default();
    let mut sequence = 0u32;
    for k in plant.first_cycle()..plant.end_cycle() {
        let header = plant.header(k);
        let nav = stamped(plant.nav(k));
        let truth = stamped(plant.truth(k));
        log(sink, &mut sequence, channels.nav, &nav)?;
        log(sink, &mut sequence, channels.truth, &truth)?;
        let tracks = stamped(sonar.step(&nav, &truth));
        log(sink, &mut sequence, channels.tracks, &tracks)?;
        let guidance = stamped(planner.step(&nav, &tracks));
        log(sink, &mut sequence, channels.guidance, &guidance)?;
        let (fins, _) = autopilot.step(&nav, &guidance);
        let fins = stamped(fins);
        log(sink, &mut sequence, channels.fins, &fins)?;
        each(&nav, &tracks, &guidance, &fins);
        if let Some(scene) = scene.as_mut() {
            scene.scene.feed(&nav);
            scene.scene.feed(&truth);
            scene.scene.feed(&tracks);
            scene.scene.feed(&guidance);
            scene.write_ready(sink)?;
        }
        let end = plant
            .advance(k, Some(&fins))
            .map_err(|e| InProcessError::Plant(e.to_string()))?
            .end_reason;
        for (process, channel) in TIMED.iter().zip(channels.timing) {
            let timing = StageTiming {
                header: Header {
                    publish_ns: monotonic_ns(),
                    ..header
                },
                process: *process as u32,
                end_reason: if *process == ProcessKind::Plant {
                    end
                } else {
                    end_reason::NONE
                },
                ..StageTiming::default()
            };
            log(sink, &mut sequence, channel, &timing)?;
        }
        run.cycles = k + 1;
        run.sim_time_s = (k + 1) as f64 * period;
        if end != end_reason::NONE {
            run.end_reason = end;
            break;
        }
    }
    if let Some(scene) = scene.as_mut() {
        scene.write_finished(sink)?;
    }
    sink.flush()?;
    run.wall_ns = monotonic_ns() - start;
    run.samples_logged = u64::from(sequence);
    Ok(run)
}

/// A sample with its publish stamp set, as the runtime stamps it on send.
fn stamped<T: Topic>(mut sample: T) -> T {
    sample.header_mut().publish_ns = monotonic_ns();
    sample
}

/// Writes `sample` as the logger does: JSON, log and publish time the simulation time.
fn log<T: Topic + serde::Serialize, W: Write + Seek>(
    sink: &mut McapSink<W>,
    sequence: &mut u32,
    channel: ChannelId,
    sample: &T,
) -> Result<(), auv_logger::LogError> {
    let time = (sample.header().sim_time_s * 1e9).round().max(0.0) as u64;
    *sequence = sequence.wrapping_add(1);
    sink.write_json(channel, *sequence, time, time, sample)
}
