//! What a soak runs: its options ([`SoakOptions`]), the launch file derived from Fig. 17
//! ([`soak_launch`]) and why a soak could not be run or read ([`SoakError`]).

use std::path::{Path, PathBuf};
use std::time::Duration;

/// How long the run may take to say that its processes have started.
pub(super) const START_TIMEOUT: Duration = Duration::from_secs(120);

/// How far beyond what the vehicle can fly in the soak the appended leg ends: the NPS AUV II
/// cruises at about 3 m/s, so a leg of 10 m per second of soak is never finished.
pub(super) const FAR_M_PER_S: f64 = 10.0;

/// What a soak runs and how it watches.
#[derive(Debug, Clone)]
pub struct SoakOptions {
    /// The `auv` executable.
    pub auv: PathBuf,
    /// The launch file the soak's is derived from (`launch/fig17.toml`, [`fig17_launch`]).
    pub launch: PathBuf,
    /// Real time the run lasts (its time limit).
    pub duration: Duration,
    /// Memory at this time after the start is the start-up figure.
    pub warm_up: Duration,
    /// Time between two memory samples.
    pub sample_period: Duration,
    /// The working folder: the launch file goes to `DIR/logs/`, and so does the run's log.
    pub dir: PathBuf,
}

impl SoakOptions {
    /// The soak of `duration` with `auv`, from `launch/fig17.toml`, in `dir`, with a 10 s
    /// warm-up and a sample per second.
    pub fn new(auv: &Path, duration: Duration, dir: &Path) -> SoakOptions {
        SoakOptions {
            auv: auv.to_path_buf(),
            launch: fig17_launch(),
            duration,
            warm_up: Duration::from_secs(10),
            sample_period: Duration::from_secs(1),
            dir: dir.to_path_buf(),
        }
    }
}

/// The repository's `launch/fig17.toml`.
pub fn fig17_launch() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../launch/fig17.toml")
}

/// Why a soak could not be run or read.
#[derive(Debug, thiserror::Error)]
pub enum SoakError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a launch file: {source}", path.display())]
    LaunchSyntax {
        path: PathBuf,
        source: toml::de::Error,
    },
    #[error("{}: {what}", path.display())]
    LaunchShape { path: PathBuf, what: String },
    #[error("starting {}: {source}", auv.display())]
    Spawn {
        auv: PathBuf,
        source: std::io::Error,
    },
    #[error("the run did not say that it started (within {START_TIMEOUT:?}):\n{stdout}{stderr}")]
    NoStart { stdout: String, stderr: String },
    #[error("the run's output has no {what}:\n{stdout}{stderr}")]
    Output {
        what: &'static str,
        stdout: String,
        stderr: String,
    },
    #[error("{}: not the JSON expected: {source}", path.display())]
    Json {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("reading the log: {0}")]
    Log(#[from] auv_logger::LogError),
    #[error("watching the run: {0}")]
    Watch(std::io::Error),
}

/// `fig17`, the text of `launch/fig17.toml` (read from `path`), made a soak of `duration_s`:
/// real time, that time limit, the mission called `fig17_soak`, and after the last waypoint a
/// level leg at its depth, on in the last leg's horizontal direction, `FAR_M_PER_S` m per
/// second of soak long, so the vehicle is still flying it when the time limit comes. The
/// encounter with both obstacles is unchanged.
pub fn soak_launch(path: &Path, fig17: &str, duration_s: f64) -> Result<String, SoakError> {
    let shape = |what: &str| SoakError::LaunchShape {
        path: path.to_path_buf(),
        what: what.to_string(),
    };
    let mut table: toml::Table = fig17.parse().map_err(|source| SoakError::LaunchSyntax {
        path: path.to_path_buf(),
        source,
    })?;
    let mission = table
        .get_mut("mission")
        .and_then(toml::Value::as_table_mut)
        .ok_or_else(|| shape("no [mission] table"))?;
    mission.insert("name".into(), "fig17_soak".into());
    mission.insert("clock".into(), "realtime".into());
    mission.insert("time_limit_s".into(), duration_s.into());
    let waypoints = table
        .get_mut("planner")
        .and_then(toml::Value::as_table_mut)
        .and_then(|p| p.get_mut("waypoints_m"))
        .and_then(toml::Value::as_array_mut)
        .ok_or_else(|| shape("no planner.waypoints_m"))?;
    let point = |v: &toml::Value| -> Option<[f64; 3]> {
        let a = v.as_array()?;
        let c = |i: usize| {
            a.get(i)
                .and_then(|x| x.as_float().or(x.as_integer().map(|n| n as f64)))
        };
        Some([c(0)?, c(1)?, c(2)?])
    };
    let n = waypoints.len();
    let (Some(from), Some(to)) = (
        waypoints.get(n.wrapping_sub(2)).and_then(point),
        waypoints.get(n.wrapping_sub(1)).and_then(point),
    ) else {
        return Err(shape(
            "planner.waypoints_m needs two points of three numbers",
        ));
    };
    let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
    let horizontal = dx.hypot(dy);
    if horizontal <= 0.0 {
        return Err(shape(
            "the last leg of planner.waypoints_m has no horizontal direction",
        ));
    }
    let far = FAR_M_PER_S * duration_s;
    let end = [
        to[0] + dx / horizontal * far,
        to[1] + dy / horizontal * far,
        to[2],
    ];
    waypoints.push(toml::Value::Array(
        end.iter().map(|c| (*c).into()).collect(),
    ));
    toml::to_string(&table).map_err(|e| shape(&format!("cannot be written back: {e}")))
}
