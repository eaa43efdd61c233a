//! `auv_replay` replays one process of the stack against a recorded log: [`replay`] starts a
//! fresh instance of the process (the same executable, `auv child NAME`, configured from the
//! launch file the log holds, or a changed one: [`ReplayOptions::launch`],
//! [`ReplayOptions::set`]), plays the supervisor and the upstream publishers by publishing the
//! recorded inputs of every cycle through the runtime, and compares each output with the
//! recorded one ([`first_difference`]), ignoring wall-clock stamps (`header.publish_ns`; timing
//! samples are not compared). The answer is a [`ReplayReport`]: an exact match with the number
//! of samples compared, or the first [`Divergence`] (cycle, field path, both values).
//!
//! The pure parts, tested without IPC: [`Recording`] (the log's inputs and outputs per cycle),
//! [`first_difference`] and [`apply_settings`] (`key.path=value` edits of a launch file). Every
//! failure is a [`ReplayError`].

mod compare;
mod driver;
mod error;
mod recording;
mod report;
mod settings;

pub use compare::{compare_cycle, first_difference, without_stamps, Difference};
pub use driver::{replay, ReplayOptions, REPLAYABLE};
pub use error::ReplayError;
pub use recording::{Recording, RUN_METADATA};
pub use report::{Divergence, ReplayReport};
pub use settings::apply_settings;
