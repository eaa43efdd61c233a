//! Launch files: the TOML that describes one run, read and validated once.
//!
//! [`LaunchFile`] is the whole file: the mission, the vehicle's start, the obstacles, every
//! stage's configuration (the plant's, sonar's, planner's and autopilot's own types), the
//! [`DeadlineSettings`] (which give the run's `auv_analysis::Budgets`), the [`Responses`] to a
//! process that dies or hangs, the [`FaultSpec`]s to inject, the [`RealtimeSettings`] and the
//! automatic placement on a [`Machine`], and the logger's settings. Every error names the file,
//! the line and the key ([`LaunchError`], [`locate`], [`key_at`]). Unknown keys are errors, so a
//! misspelt tunable never silently falls back to its default. [`set_key`] changes a key by its
//! dotted path, as replay's `--set` and a campaign's variants do. No IO beyond reading the file,
//! and nothing here starts a process.

use auv_stage_config::autopilot::AutopilotConfig;
use auv_stage_config::planner::PlannerConfig;
use auv_stage_config::plant::PlantConfig;
use auv_stage_config::sonar::SonarConfig;
use ipc_types::MAX_OBSTACLES;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A whole launch file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaunchFile {
    pub mission: Mission,
    /// Where and how the vehicle starts.
    pub vehicle: VehicleStart,
    /// Vehicle model settings; defaults are the NPS AUV II with the paper's fin limits.
    #[serde(default)]
    pub plant: PlantConfig,
    /// Fin autopilot; defaults are the paper's gains.
    #[serde(default)]
    pub autopilot: AutopilotConfig,
    /// Waypoints and the guidance algorithm.
    pub planner: PlannerConfig,
    /// Obstacle sensing; defaults to the ideal sensor.
    #[serde(default)]
    pub sonar: SonarConfig,
    /// The world's obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    #[serde(default)]
    pub logger: LogSettings,
    #[serde(default)]
    pub deadlines: DeadlineSettings,
    #[serde(default)]
    pub realtime: RealtimeSettings,
    /// What the supervisor does when a process dies or hangs.
    #[serde(default)]
    pub responses: Responses,
    /// Faults to inject, for fault-isolated testing.
    #[serde(default)]
    pub faults: Vec<FaultSpec>,
}

pub use auv_stage_config::plant::ClockMode;

pub mod child;
mod deadlines;
mod edit;
mod placement;
mod responses;
mod values;

pub use deadlines::DeadlineSettings;
use deadlines::MAX_DEADLINE_S;
pub use edit::{key_at, line_of, locate, set_key, MissingTables};
#[cfg(test)]
use placement::LOGGER_NICE;
pub use placement::{Machine, RealtimeSettings, AUTO_FIFO_PRIORITY};
pub use responses::{Action, Child, FaultKind, FaultSpec, Response, Responses};
use values::{finite, non_negative_at_most, positive_at_most};

/// The `[mission]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mission {
    /// Name of the run, used in the log file's name.
    pub name: String,
    /// Control rate, Hz: every process runs once per period.
    pub control_rate_hz: f64,
    /// The run ends unsuccessfully when the last waypoint is not reached by then, s of
    /// simulation time.
    pub time_limit_s: f64,
    #[serde(default = "default_clock")]
    pub clock: ClockMode,
}

fn default_clock() -> ClockMode {
    ClockMode::Lockstep
}

/// The `[vehicle]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleStart {
    /// Start position, NED, m.
    pub position_m: [f64; 3],
    /// Start heading, deg from north toward east.
    #[serde(default)]
    pub heading_deg: f64,
    /// Start pitch, deg, positive nose up.
    #[serde(default)]
    pub pitch_deg: f64,
}

/// One `[[obstacles]]` entry: a sphere moving at constant velocity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    pub id: u32,
    /// Centre at time 0, NED, m.
    pub position_m: [f64; 3],
    /// Constant velocity, NED, m/s.
    #[serde(default)]
    pub velocity_mps: [f64; 3],
    /// Radius of the obstacle's sphere, m (the paper's obstacle circle: 60 m).
    pub radius_m: f64,
}

/// The `[logger]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogSettings {
    /// Folder of the run's MCAP file, relative to the working directory.
    #[serde(default = "default_log_dir")]
    pub dir: PathBuf,
}

fn default_log_dir() -> PathBuf {
    PathBuf::from("logs")
}

impl Default for LogSettings {
    fn default() -> Self {
        LogSettings {
            dir: default_log_dir(),
        }
    }
}

/// Longest mission a launch file may ask for, s of simulation time (a day).
const MAX_TIME_LIMIT_S: f64 = 86_400.0;
/// The farthest a launch file may place anything from the origin (the vehicle, a waypoint, an
/// obstacle), and the largest obstacle radius, m. With [`MAX_OBSTACLE_SPEED_MPS`] and a day's
/// time limit an obstacle ends within 1e6 + 50 * 86,400 = 5.3e6 m, inside what a sample may
/// hold ([`ipc_types::MAX_COORDINATE_M`], 1e7 m): nothing the launch file accepts is
/// refused at run time.
const MAX_LAUNCH_COORDINATE_M: f64 = 1.0e6;
/// The fastest obstacle, m/s: a torpedo goes about 25 m/s; 50 m/s leaves room and stays far
/// below the samples' bound.
const MAX_OBSTACLE_SPEED_MPS: f64 = 50.0;
/// The longest mission name: it begins every file name of the run
/// (`<mission>-<run id>-<n>.summary.json`, about 40 characters more), which stays far below
/// the 255 bytes a file name may have.
const MAX_MISSION_NAME_LEN: usize = 64;
/// Highest control rate, Hz.
const MAX_CONTROL_RATE_HZ: f64 = 10_000.0;
/// Lowest control rate, Hz: below it a cycle of the 3 m/s vehicle is metres of travel, and the
/// periods, budgets and hang limits derived from it stop meaning anything.
const MIN_CONTROL_RATE_HZ: f64 = 1.0;

/// Why a launch file was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LaunchError {
    #[error("{}: cannot read: {reason}", file.display())]
    Unreadable { file: PathBuf, reason: String },
    #[error("{}:{line}: {}{message}", file.display(), if key.is_empty() { String::new() } else { format!("{key}: ") })]
    Invalid {
        file: PathBuf,
        line: usize,
        key: String,
        message: String,
    },
}

/// The largest launch file read, bytes: a launch file is a page or two of settings (with every
/// term set of the paper spelt out, a few kilobytes), and its text goes into every log.
pub const MAX_LAUNCH_BYTES: u64 = 1 << 20;

/// The text of the launch file `path`: a regular file (a symlink to one is followed) of at
/// most [`MAX_LAUNCH_BYTES`], in UTF-8. A device, a FIFO or a folder is refused before it is
/// opened, so neither `/dev/zero` nor a pipe nobody writes to can hold the reader.
pub fn read_launch_text(path: &Path) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind, Read};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            "not a regular file (a launch file is one)",
        ));
    }
    let too_big = || {
        Error::new(
            ErrorKind::InvalidData,
            format!("larger than {MAX_LAUNCH_BYTES} bytes (a launch file is a few kilobytes)"),
        )
    };
    if meta.len() > MAX_LAUNCH_BYTES {
        return Err(too_big());
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(MAX_LAUNCH_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_LAUNCH_BYTES {
        return Err(too_big());
    }
    String::from_utf8(bytes)
        .map_err(|e| Error::new(ErrorKind::InvalidData, format!("not UTF-8 text: {e}")))
}

impl LaunchFile {
    /// What the run's metrics need of it, as the supervisor and the report both make it.
    pub fn metrics_setup(&self) -> auv_analysis::MetricsSetup {
        auv_analysis::MetricsSetup {
            waypoints_m: self.planner.waypoints_m.clone(),
            fin_limit_rad: self.plant.fin_limit_deg.to_radians(),
            vehicle_radius_m: self.planner.vehicle_radius_m,
            period_s: self.control_period_s(),
            acceptance_radius_m: self.planner.acceptance_radius_m,
            avoidance_radius_m: self.planner.avoidance_radius_m,
        }
    }

    /// What the analysis of the run needs of it, as the run records it in its log.
    pub fn run_setup(&self) -> auv_analysis::RunSetup {
        auv_analysis::RunSetup {
            mission: self.mission.name.clone(),
            metrics: self.metrics_setup(),
            budgets: self.deadlines.budgets(self.control_period_s()),
        }
    }

    /// Reads and validates `path`.
    pub fn load(path: &Path) -> Result<LaunchFile, LaunchError> {
        let text = read_launch_text(path).map_err(|e| LaunchError::Unreadable {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        LaunchFile::parse(path, &text)
    }

    /// Parses and validates the text of launch file `path`.
    pub fn parse(path: &Path, text: &str) -> Result<LaunchFile, LaunchError> {
        let invalid = |key: String, message: String| {
            let line = locate(text, &key);
            LaunchError::Invalid {
                file: path.to_path_buf(),
                line,
                key,
                message,
            }
        };
        let launch: LaunchFile = toml::from_str(text).map_err(|e| {
            let (line, mut key) = match e.span() {
                Some(span) => (line_of(text, span.start), key_at(text, span.start)),
                None => (1, String::new()),
            };
            // A missing key is reported at its table; name the key itself.
            if let Some(missing) = e
                .message()
                .strip_prefix("missing field `")
                .and_then(|rest| rest.split('`').next())
            {
                key = if key.is_empty() {
                    missing.to_string()
                } else {
                    format!("{key}.{missing}")
                };
            }
            LaunchError::Invalid {
                file: path.to_path_buf(),
                line,
                key,
                message: one_line(e.message()),
            }
        })?;
        launch
            .validate()
            .map_err(|(key, message)| invalid(key, message))?;
        Ok(launch)
    }

    /// The planner's configuration as its process gets it: the launch file's `[planner]`, with
    /// the guard's field of view taken from the sonar when the launch file leaves it out (a
    /// realistic sonar's half angles; the ideal sensor sees all round).
    pub fn planner_config(&self) -> PlannerConfig {
        let mut planner = self.planner.clone();
        let guard = &mut planner.extensions.guard;
        if guard.view_half_angles_deg.is_none() {
            if let auv_stage_config::sonar::SonarModel::Realistic(c) = &self.sonar.model {
                guard.view_half_angles_deg =
                    Some([c.half_fov_horizontal_deg, c.half_fov_vertical_deg]);
            }
        }
        planner
    }

    /// Checks what the types alone cannot; the error is the key path and the reason.
    fn validate(&self) -> Result<(), (String, String)> {
        let m = &self.mission;
        finite("mission.control_rate_hz", m.control_rate_hz)?;
        if !(MIN_CONTROL_RATE_HZ..=MAX_CONTROL_RATE_HZ).contains(&m.control_rate_hz) {
            return Err((
                "mission.control_rate_hz".into(),
                format!(
                    "must be in [{MIN_CONTROL_RATE_HZ}, {MAX_CONTROL_RATE_HZ}] Hz, not {}",
                    m.control_rate_hz
                ),
            ));
        }
        positive_at_most("mission.time_limit_s", m.time_limit_s, MAX_TIME_LIMIT_S)?;
        if m.name.is_empty()
            || m.name.len() > MAX_MISSION_NAME_LEN
            || !m
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err((
                "mission.name".into(),
                format!(
                    "must be 1 to {MAX_MISSION_NAME_LEN} letters, digits, '-' or '_' (it names the log and the files beside it)"
                ),
            ));
        }
        for (i, v) in self.vehicle.position_m.iter().enumerate() {
            coordinate(&format!("vehicle.position_m[{i}]"), *v)?;
        }
        for (i, w) in self.planner.waypoints_m.iter().enumerate() {
            for v in w {
                coordinate(&format!("planner.waypoints_m[{i}]"), *v)?;
            }
        }
        finite("vehicle.heading_deg", self.vehicle.heading_deg)?;
        finite("vehicle.pitch_deg", self.vehicle.pitch_deg)?;
        if self.vehicle.pitch_deg.abs() >= 90.0 {
            return Err((
                "vehicle.pitch_deg".into(),
                "must be inside (-90, 90)".into(),
            ));
        }
        self.deadlines.validate()?;
        for process in ipc_types::ProcessKind::CHILDREN {
            let r = self.responses.of(process);
            non_negative_at_most(
                &format!("responses.{}.backoff_s", process.name()),
                r.backoff_s,
                MAX_DEADLINE_S,
            )?;
            let key = format!("responses.{}.after_restarts", process.name());
            match r.after_restarts {
                Some(Action::Restart) => {
                    return Err((key, "must be \"degrade\" or \"abort\"".into()));
                }
                Some(Action::Degrade) if process == ipc_types::ProcessKind::Plant => {
                    return Err((
                        key,
                        "must be \"abort\": the run cannot go on without the plant".into(),
                    ));
                }
                _ => {}
            }
        }
        for (i, f) in self.faults.iter().enumerate() {
            non_negative_at_most(
                &format!("faults[{i}].at_s"),
                f.at_s,
                self.mission.time_limit_s,
            )?;
            let duration = format!("faults[{i}].duration_s");
            match f.kind {
                // A hang is wall time the whole run waits through.
                FaultKind::Hang => positive_at_most(&duration, f.duration_s, MAX_DEADLINE_S)?,
                _ => non_negative_at_most(&duration, f.duration_s, self.mission.time_limit_s)?,
            }
            non_negative_at_most(
                &format!("faults[{i}].latency_s"),
                f.latency_s,
                MAX_DEADLINE_S,
            )?;
        }
        for process in ipc_types::ProcessKind::CHILDREN {
            self.realtime
                .of(process)
                .validate()
                .map_err(|e| (format!("realtime.{}", process.name()), e))?;
        }
        self.plant
            .validate()
            .map_err(|e| section_error("plant", e.to_string()))?;
        self.autopilot
            .validate()
            .map_err(|e| section_error("autopilot", e.to_string()))?;
        self.planner
            .validate()
            .map_err(|e| section_error("planner", e.to_string()))?;
        self.validate_legs()?;
        self.sonar
            .validate()
            .map_err(|e| section_error("sonar", e.to_string()))?;
        self.logger.validate()?;
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err((
                "obstacles".into(),
                format!(
                    "{} obstacles; at most {MAX_OBSTACLES} are supported",
                    self.obstacles.len()
                ),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            for (j, v) in o.position_m.iter().enumerate() {
                coordinate(&format!("obstacles[{i}].position_m[{j}]"), *v)?;
            }
            for (j, v) in o.velocity_mps.iter().enumerate() {
                finite(&format!("obstacles[{i}].velocity_mps[{j}]"), *v)?;
            }
            let speed = o.velocity_mps.iter().map(|v| v * v).sum::<f64>().sqrt();
            if speed > MAX_OBSTACLE_SPEED_MPS {
                return Err((
                    format!("obstacles[{i}].velocity_mps"),
                    format!(
                        "{speed} m/s; at most {MAX_OBSTACLE_SPEED_MPS} m/s (nothing under water \
                         goes faster)"
                    ),
                ));
            }
            positive_at_most(
                &format!("obstacles[{i}].radius_m"),
                o.radius_m,
                MAX_LAUNCH_COORDINATE_M,
            )?;
            if self.obstacles[..i].iter().any(|p| p.id == o.id) {
                return Err((
                    format!("obstacles[{i}].id"),
                    format!("id {} is used twice", o.id),
                ));
            }
        }
        Ok(())
    }

    /// Every leg of the track at least as long as the vehicle's tightest turn
    /// ([`MIN_TURNING_RADIUS_M`](auv_stage_config::plant::MIN_TURNING_RADIUS_M)): a shorter one cannot be flown as a track.
    fn validate_legs(&self) -> Result<(), (String, String)> {
        let radius_m = auv_stage_config::plant::MIN_TURNING_RADIUS_M;
        for (i, leg) in self.planner.waypoints_m.windows(2).enumerate() {
            let length_m = leg[0]
                .iter()
                .zip(&leg[1])
                .map(|(a, b)| (b - a) * (b - a))
                .sum::<f64>()
                .sqrt();
            if length_m < radius_m {
                return Err((
                    format!("planner.waypoints_m[{}]", i + 1),
                    format!(
                        "{length_m:.2} m from waypoint {i}, closer than the vehicle's minimum \
                         turning radius of {radius_m} m"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The control period, s.
    pub fn control_period_s(&self) -> f64 {
        1.0 / self.mission.control_rate_hz
    }
}

impl LogSettings {
    /// The log folder is created when missing, but its parent must be a folder already: a
    /// folder that does not exist there is a typo, found before any process starts.
    fn validate(&self) -> Result<(), (String, String)> {
        let refuse = |message: String| Err(("logger.dir".to_string(), message));
        let dir = &self.dir;
        if dir.as_os_str().is_empty() {
            return refuse("must name a folder".into());
        }
        if dir.exists() {
            return if dir.is_dir() {
                Ok(())
            } else {
                refuse(format!("{} exists and is not a folder", dir.display()))
            };
        }
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if parent.is_dir() {
            Ok(())
        } else {
            refuse(format!(
                "{} cannot be created: {} is not an existing folder",
                dir.display(),
                parent.display()
            ))
        }
    }
}

/// The error of a section's own check, keyed by the first key path its message names in
/// backquotes, or by its leading word when it starts `KEY must`, within `section`.
pub(crate) fn section_error(section: &str, message: String) -> (String, String) {
    let quoted = message.split('`').nth(1);
    let leading = message
        .split_whitespace()
        .next()
        .filter(|w| message[w.len()..].starts_with(" must"));
    let is_key = |k: &&str| {
        !k.is_empty()
            && k.chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '[' | ']'))
    };
    let key = match quoted.filter(is_key).or(leading.filter(is_key)) {
        Some(k) => format!("{section}.{k}"),
        None => section.to_string(),
    };
    (key, message)
}

/// A coordinate: finite and within [`MAX_LAUNCH_COORDINATE_M`] of the origin.
pub(crate) fn coordinate(key: &str, value: f64) -> Result<(), (String, String)> {
    finite(key, value)?;
    if value.abs() > MAX_LAUNCH_COORDINATE_M {
        return Err((
            key.to_string(),
            format!("must be within {MAX_LAUNCH_COORDINATE_M} m of the origin, not {value}"),
        ));
    }
    Ok(())
}

/// A message on one line: the parser's multi-line hints joined.
pub(crate) fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

#[cfg(test)]
mod tests;
