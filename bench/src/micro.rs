//! Measurements inside this process: one planner step, the logger's write path, and the whole
//! control loop without IPC.

use crate::inprocess::{run_in_process, InProcessError, InProcessRun};
use auv_analysis::timing::Distribution;
use auv_launch::LaunchFile;
use auv_logger::{McapSink, SinkOptions};
use auv_planner::PlannerStage;
use auv_runtime::monotonic_ns;
use ipc_types::{track_status, Header, NavState, ObstacleTracks, ProcessKind, Topic, Track};
use std::io::BufWriter;
use std::path::Path;

/// Steps in one timed batch of the planner benchmark (a batch is long against the clock's
/// resolution, short against a scheduler tick).
const PLANNER_BATCH: usize = 100;

/// The time of one MVFF planner step with `obstacles` confirmed tracks around the vehicle,
/// per batch of [`PLANNER_BATCH`] steps, ns per step; planner configuration from `launch`.
pub fn planner_step(
    launch: &LaunchFile,
    obstacles: usize,
    batches: usize,
) -> Result<Distribution, String> {
    let mut stage = PlannerStage::new(launch.planner_config()).map_err(|e| e.to_string())?;
    let start = launch
        .planner
        .waypoints_m
        .first()
        .copied()
        .unwrap_or([0.0; 3]);
    let end = launch
        .planner
        .waypoints_m
        .last()
        .copied()
        .unwrap_or([100.0, 0.0, 0.0]);
    let heading = (end[1] - start[1]).atan2(end[0] - start[0]);
    let nav = NavState {
        header: Header::new(0, 0.0),
        position_m: start,
        euler_rad: [0.0, 0.0, heading],
        velocity_ned_mps: [3.0 * heading.cos(), 3.0 * heading.sin(), 0.0],
        ..NavState::default()
    };
    let mut tracks = ObstacleTracks {
        header: Header::new(0, 0.0),
        count: obstacles as u32,
        ..ObstacleTracks::default()
    };
    // Obstacles spread over the half plane ahead, inside the avoidance radius: every one takes
    // part in the force sum.
    let reach = launch.planner.avoidance_radius_m * 0.5;
    for (i, slot) in tracks.tracks.iter_mut().take(obstacles).enumerate() {
        let bearing = heading + (i as f64 / obstacles.max(1) as f64 - 0.5) * std::f64::consts::PI;
        *slot = Track {
            id: i as u32 + 1,
            status: track_status::CONFIRMED,
            position_m: [
                start[0] + reach * bearing.cos(),
                start[1] + reach * bearing.sin(),
                start[2] + (i as f64 - obstacles as f64 / 2.0),
            ],
            velocity_mps: [-0.5, 0.25, 0.0],
            radius_m: 10.0,
            ..Track::default()
        };
    }
    let mut per_step = Vec::with_capacity(batches);
    let mut sink = 0.0;
    for _ in 0..batches {
        let t0 = monotonic_ns();
        for _ in 0..PLANNER_BATCH {
            sink += std::hint::black_box(stage.step(std::hint::black_box(&nav), &tracks))
                .heading_cmd_rad;
        }
        per_step.push((monotonic_ns() - t0) / PLANNER_BATCH as u64);
    }
    std::hint::black_box(sink);
    Ok(Distribution::of(&mut per_step))
}

/// Samples per second the logger's write path takes into a compressed MCAP file in `dir`: the
/// mix of one control cycle (navigation, truth, tracks with `obstacles` entries, guidance, fin
/// command, five timing samples), `cycles` times.
pub fn logger_throughput(dir: &Path, cycles: u64, obstacles: usize) -> Result<(f64, u64), String> {
    use ipc_types::{FinCommand, Guidance, ObstacleTruth, StageTiming};
    let path = dir.join("logger-throughput.mcap");
    let file = std::fs::File::create(&path).map_err(|e| e.to_string())?;
    let mut sink =
        McapSink::new(BufWriter::new(file), SinkOptions::default()).map_err(|e| e.to_string())?;
    let e = |e: auv_logger::LogError| e.to_string();
    let nav_c = sink
        .add_json_topic_for::<NavState>(&NavState::service_name(ProcessKind::Plant))
        .map_err(e)?;
    let truth_c = sink
        .add_json_topic_for::<ObstacleTruth>(&ObstacleTruth::service_name(ProcessKind::Plant))
        .map_err(e)?;
    let tracks_c = sink
        .add_json_topic_for::<ObstacleTracks>(&ObstacleTracks::service_name(ProcessKind::Sonar))
        .map_err(e)?;
    let guidance_c = sink
        .add_json_topic_for::<Guidance>(&Guidance::service_name(ProcessKind::Planner))
        .map_err(e)?;
    let fins_c = sink
        .add_json_topic_for::<FinCommand>(&FinCommand::service_name(ProcessKind::Autopilot))
        .map_err(e)?;
    let timing_c = sink
        .add_json_topic_for::<StageTiming>(&StageTiming::service_name(ProcessKind::Plant))
        .map_err(e)?;
    let mut truth = ObstacleTruth {
        count: obstacles as u32,
        ..ObstacleTruth::default()
    };
    let mut tracks = ObstacleTracks {
        count: obstacles as u32,
        ..ObstacleTracks::default()
    };
    for i in 0..obstacles {
        truth.obstacles[i].id = i as u32;
        truth.obstacles[i].position_m = [i as f64 * 10.1, -3.3, 42.0];
        tracks.tracks[i].id = i as u32;
        tracks.tracks[i].covariance = [[0.123_456_789; 6]; 6];
    }
    let mut written = 0u64;
    let t0 = monotonic_ns();
    for k in 0..cycles {
        let header = Header::new(k, k as f64 * 0.02);
        let time = (header.sim_time_s * 1e9) as u64;
        let seq = k as u32;
        let nav = NavState {
            header,
            position_m: [k as f64 * 0.06, 1.0 / (k as f64 + 1.0), 50.0],
            ..NavState::default()
        };
        truth.header = header;
        tracks.header = header;
        sink.write_json(nav_c, seq, time, time, &nav).map_err(e)?;
        sink.write_json(truth_c, seq, time, time, &truth)
            .map_err(e)?;
        sink.write_json(tracks_c, seq, time, time, &tracks)
            .map_err(e)?;
        sink.write_json(
            guidance_c,
            seq,
            time,
            time,
            &Guidance {
                header,
                ..Guidance::default()
            },
        )
        .map_err(e)?;
        sink.write_json(
            fins_c,
            seq,
            time,
            time,
            &FinCommand {
                header,
                ..FinCommand::default()
            },
        )
        .map_err(e)?;
        for _ in 0..5 {
            sink.write_json(
                timing_c,
                seq,
                time,
                time,
                &StageTiming {
                    header,
                    ..StageTiming::default()
                },
            )
            .map_err(e)?;
        }
        written += 10;
    }
    sink.finish().map_err(e)?;
    let seconds = (monotonic_ns() - t0) as f64 / 1e9;
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let _ = std::fs::remove_file(&path);
    Ok((written as f64 / seconds, bytes))
}

/// The whole control loop of `launch` without IPC, logged into a file in `dir`.
pub fn no_ipc(
    launch: &LaunchFile,
    launch_path: &Path,
    dir: &Path,
) -> Result<InProcessRun, InProcessError> {
    let path = dir.join("no-ipc.mcap");
    let mut sink = McapSink::create(&path, SinkOptions::default())?;
    let run = run_in_process(launch, launch_path, &mut sink, |_, _, _, _| {})?;
    sink.finish()?;
    let _ = std::fs::remove_file(&path);
    Ok(run)
}
