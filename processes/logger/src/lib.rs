//! `auv_logger` is the AUV logger's storage layer: a pure MCAP sink with no IPC and no clock.
//! [`McapSink`] writes JSON topics ([`McapSink::add_json_topic`], `json` message encoding with a
//! `jsonschema` schema, see [`json_schema_of`]) into a chunked, compressed (zstd by default,
//! see [`SinkOptions`] and [`Compression`]), indexed MCAP file with statistics and a summary
//! section, plus metadata records and attachments, and [`McapSink::finish`] closes it and
//! returns a [`LogSummary`]. The reading side ([`read_messages`], [`LogFile`],
//! [`LoggedMessage`]) is for our own tests and tools. Every failure is a [`LogError`].
//! [`recover`] turns a log cut short by a crash into a finished one.
//! [`LoggerProcessConfig`] is what the logger process is started with; [`foxglove`] holds
//! Foxglove's well-known message types the log uses for people (`foxglove.Log`,
//! `foxglove.SceneUpdate`, `foxglove.FrameTransform`, `foxglove.PoseInFrame`), and [`scene`]
//! computes the run's 3D scene from the samples ([`scene::Scene`]), which [`SceneLog`] writes
//! into a sink. [`time::TimeBase`] puts log times on the simulation clock (lockstep) or the
//! wall clock (real time). [`observer`] holds the logger process's decisions (when to flush,
//! which samples to keep, its own timing, the log line of an event), and [`Recorder`] is the
//! run's log as the process writes it (a channel for every topic, the scene, the events' log
//! lines, the logger's own timing, the flushes), so the process only reads topics and hands
//! their samples on.
//!
//! ```
//! use std::io::Cursor;
//! use auv_logger::{McapSink, SinkOptions, LogFile, json_schema_of};
//!
//! #[derive(serde::Serialize, schemars::JsonSchema)]
//! struct Depth { depth_m: f64 }
//!
//! let mut sink = McapSink::new(Cursor::new(Vec::new()), SinkOptions::default())?;
//! let depth = sink.add_json_topic("depth", "Depth", &json_schema_of::<Depth>())?;
//! sink.write_json(depth, 0, 1_000, 1_000, &Depth { depth_m: 2.5 })?;
//! let (summary, cursor) = sink.finish_into_inner()?;
//! assert_eq!(summary.message_count, 1);
//! let messages = LogFile::from_bytes(cursor.into_inner()).messages()?;
//! assert_eq!(messages[0].json, serde_json::json!({ "depth_m": 2.5 }));
//! # Ok::<(), auv_logger::LogError>(())
//! ```

mod error;
mod format;
pub mod foxglove;
pub mod observer;
mod process;
mod read;
mod record;
mod recover;
pub mod scene;
mod scene_log;
mod schema;
mod sink;
mod summary;
pub mod time;

#[cfg(test)]
mod tests;

pub use error::LogError;
pub use format::{ChannelId, MESSAGE_ENCODING, SCHEMA_ENCODING};
pub use process::LoggerProcessConfig;
pub use read::{
    read_messages, LogFile, LoggedAttachment, LoggedChannel, LoggedMessage, LoggedMetadata,
};
pub use record::{RecordError, Recorder, LOG_TOPIC};
pub use recover::{is_unfinished, recover, recover_in_place, Recovered};
pub use scene_log::SceneLog;
pub use schema::json_schema_of;
pub use sink::{Compression, McapSink, SinkOptions};
pub use summary::LogSummary;
