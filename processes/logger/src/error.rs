//! The crate's error type.

use std::path::PathBuf;

use crate::format::ChannelId;

/// Everything that can go wrong while writing or reading a log.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// Creating the log file or one of its parent directories failed (this includes the file
    /// already existing: [`McapSink::create`](crate::McapSink::create) never overwrites a log).
    #[error("cannot create log file {}: {source}", path.display())]
    Create {
        /// The file or directory that could not be created.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file given to recover is not an MCAP file (it does not start with the MCAP magic):
    /// nothing is written, the file stays as it is.
    #[error("{} is not an MCAP file (it does not start with the MCAP magic); left as it is", path.display())]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// Reading a log file into memory failed.
    #[error("cannot read log file {}: {source}", path.display())]
    Read {
        /// The file that could not be read.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Flushing the underlying writer failed.
    #[error("log I/O failed: {0}")]
    Io(#[from] std::io::Error),
    /// The MCAP library reported an error (I/O while writing, or a malformed file while reading).
    #[error("MCAP error: {0}")]
    Mcap(#[from] mcap::McapError),
    /// A channel id that this sink did not hand out.
    #[error("unknown channel {0}")]
    UnknownChannel(ChannelId),
    /// The topic was already added with a different schema name or schema.
    #[error("topic {topic:?} was already added with a different schema")]
    TopicConflict {
        /// The topic.
        topic: String,
    },
    /// A JSON schema could not be serialized.
    #[error("cannot serialize the JSON schema of topic {topic:?}: {source}")]
    Schema {
        /// The topic.
        topic: String,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// A message could not be serialized to JSON.
    #[error("cannot serialize a message on topic {topic:?} to JSON: {source}")]
    Encode {
        /// The topic.
        topic: String,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// A message read back from a log is not valid JSON.
    #[error("message {sequence} on topic {topic:?} (log time {log_time_ns} ns) is not valid JSON: {source}")]
    Decode {
        /// The topic.
        topic: String,
        /// The message's sequence number.
        sequence: u32,
        /// The message's log time.
        log_time_ns: u64,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// A channel read back from a log does not use the `json` message encoding.
    #[error("topic {topic:?} has message encoding {encoding:?}, not \"json\"")]
    NotJson {
        /// The topic.
        topic: String,
        /// The channel's message encoding.
        encoding: String,
    },
    /// A JSON schema read back from a log is not valid JSON.
    #[error("the schema {schema_name:?} of topic {topic:?} is not valid JSON: {source}")]
    BadSchema {
        /// The topic.
        topic: String,
        /// The schema's name.
        schema_name: String,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// The log has no summary section, or its summary has no statistics record (for example
    /// because the writer was killed before [`McapSink::finish`](crate::McapSink::finish)).
    #[error("the log has no summary statistics (was it finished?)")]
    NoSummary,
}
