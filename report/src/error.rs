//! [`ReportError`]: everything that can go wrong while reporting.

use std::path::PathBuf;

/// Everything that can go wrong while reporting.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("no log file given")]
    NoFile,
    #[error("{}: {source}", path.display())]
    Log {
        path: PathBuf,
        source: auv_logger::LogError,
    },
    #[error("{}: not a readable MCAP file: {message}", path.display())]
    Mcap { path: PathBuf, message: String },
    #[error("{}: no `run` metadata record with the run's setup (not a log of `auv run`?)", .0.display())]
    NoRunMetadata(PathBuf),
    #[error("{}: the run's setup in its metadata does not read: {message}", path.display())]
    Setup { path: PathBuf, message: String },
    #[error("{}: no navigation state in the log", .0.display())]
    Empty(PathBuf),
    #[error("the embedded font does not load")]
    Font,
    #[error("cannot create {}: {source}", path.display())]
    OutDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("drawing {}: {message}", path.display())]
    Plot { path: PathBuf, message: String },
}
