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
    /// flushed to disk, s of wall time: what a killed logger loses at most.
    pub flush_interval_s: f64,
    /// Stored in the file as the metadata record `run`: run id, clock mode, launch file.
    pub metadata: BTreeMap<String, String>,
}

impl LoggerProcessConfig {
    /// The flush interval the supervisor uses unless told otherwise, s.
    pub const DEFAULT_FLUSH_INTERVAL_S: f64 = 1.0;
}
