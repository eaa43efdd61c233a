//! The supervisor: reads a launch file, starts the run's processes, follows the run and stops it.
//!
//! [`run`] takes a validated [`LaunchFile`] (`auv-launch`) to the end of the mission: it creates
//! every iceoryx2 service, starts the five children ([`Programs`] says where their executables
//! are, [`child_config`] what each is told), waits until each has joined, starts the plant, feeds
//! every cycle's samples to the run's `auv_analysis::Metrics`, notices a child that dies or a
//! run that stalls, stops the children in order (logger last to see data, first to be stopped)
//! and returns a [`RunOutcome`] with the [`Summary`]. Whatever happens, a run leaves no process
//! and no iceoryx2 file behind. What the run does is decided by [`engine::Engine`], a state
//! machine fed with what `run` reads and sees (samples, timing, deaths, joins, the time) and
//! answering with [`engine::Effect`]s that `run` carries out; its decisions are
//! [`decide`]'s pure functions. [`run_and_report`] is `auv run`: the run and its printed
//! summary.

pub mod cpu_claim;
pub mod decide;
pub mod engine;
mod outcome;
mod run;

use auv_analysis::Summary;
pub use auv_launch::child::{child_config, Restart, RunContext};
use auv_launch::LaunchFile;
pub use auv_runtime::{per_process_supervisor, ChildProcess, Programs};
pub use outcome::{Incident, RunEnd};
pub use run::{run, RunError, RunOptions, RunOutcome};

/// Exit code of a run that reached its last waypoint.
pub const EXIT_COMPLETE: u8 = 0;
/// Exit code of a run that failed (a process died, the run stalled, set-up failed).
pub const EXIT_FAILED: u8 = 1;
/// Exit code of a refused launch file or command line.
pub const EXIT_USAGE: u8 = 2;
/// Exit code of a run that ended at its time limit without reaching the last waypoint.
pub const EXIT_TIME_LIMIT: u8 = 3;
/// Exit code of a run whose mission was aborted into the safe state.
pub const EXIT_ABORTED: u8 = 4;
/// Exit code of a run in which the vehicle entered an obstacle's sphere, however the mission
/// ended otherwise (it takes precedence over 0, 3, 4 and 6).
pub const EXIT_COLLISION: u8 = 5;
/// Exit code of a run whose planner gave up on a waypoint it kept missing.
pub const EXIT_WAYPOINT_MISSED: u8 = 6;
/// Exit code of a run that ended, but one of its outputs (the log, the summary or the timing
/// report) could not be written or is incomplete; it takes precedence over every other code
/// but a collision's (5).
pub const EXIT_OUTPUT_INCOMPLETE: u8 = 7;
/// Exit code of a run stopped by SIGINT (Ctrl-C), or by the stop of its caller (128 + SIGINT,
/// as shells report it), its log, summary and timing finished.
pub const EXIT_INTERRUPTED: u8 = 130;
/// Exit code of a run stopped by SIGTERM (128 + SIGTERM), finished as one stopped by SIGINT.
pub const EXIT_TERMINATED: u8 = 143;

/// The exit code of a process stopped by `signal` (see [`auv_runtime::stop_signal`]).
pub fn stop_exit_code(signal: Option<i32>) -> u8 {
    if signal == Some(rustix::process::Signal::TERM.as_raw()) {
        EXIT_TERMINATED
    } else {
        EXIT_INTERRUPTED
    }
}

/// The exit code of a run that ended as `end` with `summary`.
pub fn exit_code(end: RunEnd, summary: &Summary) -> u8 {
    if summary.collision {
        return EXIT_COLLISION;
    }
    match end {
        RunEnd::MissionComplete => EXIT_COMPLETE,
        RunEnd::TimeLimit => EXIT_TIME_LIMIT,
        RunEnd::WaypointMissed => EXIT_WAYPOINT_MISSED,
        RunEnd::Aborted => EXIT_ABORTED,
        RunEnd::Interrupted { signal } => stop_exit_code(signal),
    }
}

/// Writes `value` as JSON beside the log and says where; false (said on standard error) when
/// it could not be written.
fn write_json(path: &std::path::Path, what: &str, value: &impl serde::Serialize) -> bool {
    match serde_json::to_string_pretty(value) {
        Ok(json) => match std::fs::write(path, json) {
            Ok(()) => {
                auv_console::outln!("  {what:<20} {}", path.display());
                true
            }
            Err(e) => {
                auv_console::errln!("auv: the {what} was not written: {}: {e}", path.display());
                // Not left behind empty or cut short (a full disk).
                let _ = std::fs::remove_file(path);
                false
            }
        },
        Err(e) => {
            auv_console::errln!("auv: the {what} was not written: {e}");
            false
        }
    }
}

/// The exit code of a run that ended with `code` when `lost` of its outputs were not written.
pub fn with_lost_outputs(code: u8, lost: usize) -> u8 {
    if lost == 0 || code == EXIT_COLLISION {
        code
    } else {
        EXIT_OUTPUT_INCOMPLETE
    }
}

/// Loads `path`, runs it and prints the summary; what both `auv run` and `auv-supervisor` do.
/// Returns the process exit code.
pub fn run_and_report(path: &std::path::Path, options: &RunOptions) -> u8 {
    let text = match auv_launch::read_launch_text(path) {
        Ok(t) => t,
        Err(e) => {
            auv_console::errln!("auv: {}: cannot read: {e}", path.display());
            return EXIT_USAGE;
        }
    };
    let launch = match LaunchFile::parse(path, &text) {
        Ok(l) => l,
        Err(e) => {
            auv_console::errln!("auv: {e}");
            return EXIT_USAGE;
        }
    };
    auv_console::outln!(
        "auv: running {} ({}): {} Hz, {}, time limit {} s",
        launch.mission.name,
        path.display(),
        launch.mission.control_rate_hz,
        match launch.mission.clock {
            auv_launch::ClockMode::Lockstep => "lockstep",
            auv_launch::ClockMode::Realtime => "real time",
        },
        launch.mission.time_limit_s
    );
    let mut options = options.clone();
    options.on_started = Some(|run, pids| {
        let list: Vec<String> = pids
            .iter()
            .map(|(p, pid)| format!("{} {pid}", p.name()))
            .collect();
        auv_console::outln!("auv: run {run} started: {}", list.join(", "));
    });
    match run(&launch, path, &text, &options) {
        Ok(outcome) => {
            let verdict = match outcome.end {
                RunEnd::MissionComplete => "mission complete",
                RunEnd::TimeLimit => "time limit reached before the last waypoint",
                RunEnd::WaypointMissed => "waypoint missed: the planner gave up on it",
                RunEnd::Aborted => "mission aborted, vehicle in its safe state",
                RunEnd::Interrupted { .. } => "stopped by a signal",
            };
            let code = exit_code(outcome.end, &outcome.summary);
            let speed = outcome.summary.sim_time_s / outcome.wall_time.as_secs_f64().max(1e-9);
            auv_console::outln!(
                "auv: {verdict}: run {} in {:.2} s wall time ({speed:.0}x real time)",
                outcome.run_id,
                outcome.wall_time.as_secs_f64()
            );
            for c in outcome.summary.clearances.iter().filter(|c| c.collided()) {
                auv_console::outln!(
                    "auv: COLLISION: the vehicle entered the sphere of obstacle {} ({:.1} m inside it at {:.1} s)",
                    c.obstacle_id, -c.min_clearance_m, c.at_time_s
                );
            }
            auv_console::out!("{}", outcome.summary);
            auv_console::out!("{}", outcome.timing);
            for incident in outcome
                .incidents
                .iter()
                .filter(|i| i.kind != ipc_types::event_kind::RUN_STARTED)
            {
                auv_console::outln!(
                    "  event                cycle {}: {}",
                    incident.cycle,
                    incident.text
                );
            }
            // A restarted logger that could not create its file wrote none.
            for log in outcome.log_paths.iter().filter(|l| l.exists()) {
                auv_console::outln!("  log                  {}", log.display());
            }
            let first = &outcome.log_paths[0];
            let written = [
                write_json(
                    &first.with_extension("timing.json"),
                    "timing report",
                    &outcome.timing,
                ),
                write_json(
                    &first.with_extension("summary.json"),
                    "summary",
                    &outcome.summary,
                ),
            ];
            if !outcome.log_complete {
                auv_console::errln!(
                    "auv: the log is incomplete: the logger did not see the run to its end (see the events)"
                );
            }
            let lost = written.iter().filter(|w| !**w).count() + usize::from(!outcome.log_complete);
            with_lost_outputs(code, lost)
        }
        // Stopped before every child had joined: no cycle ran, but the stop is still a stop,
        // with its own exit code.
        Err(RunError::Interrupted) => {
            auv_console::errln!(
                "auv: {}: stopped by a signal before the run started",
                path.display()
            );
            stop_exit_code(auv_runtime::stop_signal())
        }
        Err(e) => {
            auv_console::errln!("auv: {}: {e}", path.display());
            EXIT_FAILED
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use auv_analysis::{Metrics, MetricsSetup};
    use ipc_types::{Header, NavState, Obstacle, ObstacleTruth};

    /// A one-cycle summary with the vehicle `distance_m` from an obstacle of radius 60 m.
    fn summary(distance_m: f64) -> Summary {
        let mut metrics = Metrics::new(MetricsSetup {
            waypoints_m: vec![[0.0; 3], [100.0, 0.0, 0.0]],
            fin_limit_rad: 0.4,
            vehicle_radius_m: 20.0,
            period_s: 0.1,
            acceptance_radius_m: 10.0,
            avoidance_radius_m: 150.0,
        });
        let mut truth = ObstacleTruth {
            header: Header::new(0, 0.0),
            count: 1,
            ..Default::default()
        };
        truth.obstacles[0] = Obstacle {
            id: 1,
            position_m: [distance_m, 0.0, 0.0],
            radius_m: 60.0,
            ..Default::default()
        };
        metrics.observe(&NavState::default(), &truth, None, None);
        metrics.summary()
    }

    #[test]
    fn a_collision_decides_the_exit_code_whatever_the_mission_did() {
        // (how the run ended, distance to the obstacle, code)
        for (end, distance_m, code) in [
            (RunEnd::MissionComplete, 100.0, EXIT_COMPLETE),
            (RunEnd::MissionComplete, 70.0, EXIT_COMPLETE),
            (RunEnd::MissionComplete, 50.0, EXIT_COLLISION),
            (RunEnd::TimeLimit, 100.0, EXIT_TIME_LIMIT),
            (RunEnd::TimeLimit, 50.0, EXIT_COLLISION),
            (RunEnd::WaypointMissed, 100.0, EXIT_WAYPOINT_MISSED),
            (RunEnd::WaypointMissed, 50.0, EXIT_COLLISION),
            (RunEnd::Aborted, 100.0, EXIT_ABORTED),
            (RunEnd::Aborted, 50.0, EXIT_COLLISION),
            (
                RunEnd::Interrupted { signal: None },
                100.0,
                EXIT_INTERRUPTED,
            ),
            (
                RunEnd::Interrupted {
                    signal: Some(rustix::process::Signal::INT.as_raw()),
                },
                100.0,
                EXIT_INTERRUPTED,
            ),
            (
                RunEnd::Interrupted {
                    signal: Some(rustix::process::Signal::TERM.as_raw()),
                },
                100.0,
                EXIT_TERMINATED,
            ),
            (
                RunEnd::Interrupted {
                    signal: Some(rustix::process::Signal::TERM.as_raw()),
                },
                50.0,
                EXIT_COLLISION,
            ),
        ] {
            assert_eq!(
                exit_code(end, &summary(distance_m)),
                code,
                "{end:?} at {distance_m} m"
            );
        }
    }
}
