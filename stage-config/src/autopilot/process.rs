//! What the autopilot process is started with: [`AutopilotProcessConfig`].

use super::config::{AutopilotConfig, AutopilotConfigError};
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
    /// `Ok` when the control period is positive and finite and the tunables pass
    /// [`AutopilotConfig::validate`].
    pub fn validate(&self) -> Result<(), AutopilotConfigError> {
        auv_vocabulary::check::positive("control_period_s", self.control_period_s)?;
        self.autopilot.validate()
    }
}
