//! The `[planner.extensions]` tables: which of the planner's layers around the paper's method
//! are on ([`Profile`], [`ExtensionsConfig`]) and the settings of each: [`ArrivalConfig`],
//! [`TrackConfig`], [`GuardConfig`]. What each layer does is the planner's
//! (`auv_planner::extensions`).

mod arrival;
mod guard;
mod track;
mod value;

pub use arrival::ArrivalConfig;
pub use guard::GuardConfig;
pub use track::TrackConfig;

use serde::{Deserialize, Serialize};

use crate::planner::PlannerConfigError;

/// Which layers are on when a layer's table does not say.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// Every layer on: the default planner.
    #[default]
    Extended,
    /// Every layer off: the paper's method exactly.
    Paper,
}

/// The `[planner.extensions]` table.
///
/// ```toml
/// [planner.extensions]
/// profile = "extended"          # or "paper"
/// [planner.extensions.arrival]  # each table optional; keys left out take their defaults
/// enabled = true
/// max_approaches = 3
/// [planner.extensions.track]
/// vertical_lookahead_m = 40.0
/// horizontal = true
/// [planner.extensions.guard]
/// margin_m = 10.0
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExtensionsConfig {
    /// Which layers are on unless their table says otherwise.
    pub profile: Profile,
    /// The arrival layer.
    pub arrival: ArrivalConfig,
    /// The track layer.
    pub track: TrackConfig,
    /// The velocity-obstacle guard.
    pub guard: GuardConfig,
}

impl ExtensionsConfig {
    /// Every layer off: the paper's planner.
    pub fn paper() -> ExtensionsConfig {
        ExtensionsConfig {
            profile: Profile::Paper,
            ..ExtensionsConfig::default()
        }
    }

    fn on(&self, enabled: Option<bool>) -> bool {
        enabled.unwrap_or(self.profile == Profile::Extended)
    }

    /// The arrival layer's settings when it is on.
    pub fn arrival(&self) -> Option<&ArrivalConfig> {
        self.on(self.arrival.enabled).then_some(&self.arrival)
    }

    /// The track layer's settings when it is on.
    pub fn track(&self) -> Option<&TrackConfig> {
        self.on(self.track.enabled).then_some(&self.track)
    }

    /// The guard's settings when it is on.
    pub fn guard(&self) -> Option<&GuardConfig> {
        self.on(self.guard.enabled).then_some(&self.guard)
    }

    /// Checks every layer's values (also those of layers that are off).
    pub fn validate(&self) -> Result<(), PlannerConfigError> {
        self.arrival.validate()?;
        self.track.validate()?;
        self.guard.validate()
    }
}
