//! The arrival layer's settings ([`ArrivalConfig`]): a waypoint is reached only within the
//! acceptance radius, and a missed one is approached again along a leg the vehicle can fly.

use serde::{Deserialize, Serialize};

use super::value::check;
use crate::planner::PlannerConfigError;

/// `[planner.extensions.arrival]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArrivalConfig {
    /// On or off; left out: as the profile says.
    pub enabled: Option<bool>,
    /// Approaches of one waypoint, the first included, before the planner gives up on it
    /// and the run ends ("waypoint missed"). Default 3. At least 1.
    pub max_approaches: u32,
    /// After a miss the vehicle flies on this far (horizontally) past the waypoint, turns and
    /// comes back to it along a straight leg, m. Default 150 m: about ten turning circles of
    /// the NPS AUV II (28.5 m across at full rudder), room to turn back and settle on the leg.
    pub reapproach_distance_m: f64,
    /// The steepest slope of that leg back, deg: when the vehicle missed the waypoint above
    /// or below it, the leg back is made longer so that it climbs or dives no steeper than
    /// this. Default 30 deg, within the 45 deg pitch limit with room to correct.
    pub reapproach_max_slope_deg: f64,
}

impl Default for ArrivalConfig {
    fn default() -> Self {
        ArrivalConfig {
            enabled: None,
            max_approaches: 3,
            reapproach_distance_m: 150.0,
            reapproach_max_slope_deg: 30.0,
        }
    }
}

impl ArrivalConfig {
    /// Checks the values.
    pub fn validate(&self) -> Result<(), PlannerConfigError> {
        if self.max_approaches == 0 {
            return Err(PlannerConfigError::InvalidSetting {
                key: "extensions.arrival.max_approaches".to_string(),
                value: 0.0,
                requirement: "at least 1",
            });
        }
        check(
            "arrival.reapproach_distance_m",
            self.reapproach_distance_m,
            0.0,
            true,
            "finite and > 0",
        )?;
        let slope = self.reapproach_max_slope_deg;
        check(
            "arrival.reapproach_max_slope_deg",
            slope,
            0.0,
            true,
            "finite, > 0 and < 90",
        )?;
        if slope >= 90.0 {
            return Err(PlannerConfigError::InvalidSetting {
                key: "extensions.arrival.reapproach_max_slope_deg".to_string(),
                value: slope,
                requirement: "finite, > 0 and < 90",
            });
        }
        Ok(())
    }
}
