//! What the logger process is started with.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The logger process's configuration, written by the supervisor to its standard input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoggerProcessConfig {
    /// The MCAP file to write; it must not exist yet.
    pub path: PathBuf,
    /// Longest time a written sample may wait in an open chunk before the chunk is closed and
    /// flushed to disk, s of wall time: what a killed logger loses at most in real time.
    pub flush_interval_s: f64,
    /// The same in simulation time, s: a lockstep run goes much faster than the wall clock, so
    /// the chunk is also closed once the samples written span this much simulation time.
    #[serde(default = "LoggerProcessConfig::default_flush_interval_sim_s")]
    pub flush_interval_sim_s: f64,
    /// The 3D scene for Foxglove (`auv/scene`, `auv/scene/transform`, `auv/scene/pose`);
    /// `None`: none is written.
    #[serde(default)]
    pub scene: Option<crate::scene::SceneConfig>,
    /// The clock of the log times: simulation time (lockstep) or wall-clock time (real time).
    #[serde(default)]
    pub log_clock: crate::time::LogClock,
    /// Stored in the file as the metadata record `run`: run id, clock mode, launch file.
    pub metadata: BTreeMap<String, String>,
}

impl LoggerProcessConfig {
    /// The flush interval the supervisor uses unless told otherwise, s.
    pub const DEFAULT_FLUSH_INTERVAL_S: f64 = 1.0;
    /// The simulation-time flush interval the supervisor uses unless told otherwise, s.
    pub const DEFAULT_FLUSH_INTERVAL_SIM_S: f64 = 1.0;

    fn default_flush_interval_sim_s() -> f64 {
        Self::DEFAULT_FLUSH_INTERVAL_SIM_S
    }
}
