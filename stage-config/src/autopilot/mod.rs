//! The autopilot's configuration: its tunables [`AutopilotConfig`] (one [`LoopConfig`] per fin
//! and a [`CommandFilter`] per command), what the autopilot process is started with
//! ([`AutopilotProcessConfig`]) and their validation ([`AutopilotConfigError`]).
//!
//! The loops these numbers configure are `auv-autopilot`'s, which re-exports every item here at
//! its own root.

mod config;
mod process;

pub use config::{
    AutopilotConfig, AutopilotConfigError, CommandFilter, LoopConfig, FIN_HARDWARE_LIMIT_DEG,
};
pub use process::AutopilotProcessConfig;
