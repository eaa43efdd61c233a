//! What the autopilot process is started with.

use crate::{AutopilotConfig, AutopilotConfigError};
use serde::{Deserialize, Serialize};

/// The autopilot process's configuration, written by the supervisor to its standard input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutopilotProcessConfig {
    /// Time between two fin commands, s: the step of the loops' integral and rate limit.
    pub control_period_s: f64,
    pub autopilot: AutopilotConfig,
}

impl AutopilotProcessConfig {
    pub fn validate(&self) -> Result<(), AutopilotConfigError> {
        self.autopilot.validate()
    }
}
