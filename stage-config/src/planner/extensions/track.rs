//! The track layer's settings ([`TrackConfig`]): the track part of the resultant flies a
//! line-of-sight command to the leg, one the vehicle can hold on a steep track.

use serde::{Deserialize, Serialize};

use super::value::check;
use crate::planner::PlannerConfigError;

/// `[planner.extensions.track]`.
///
/// Line of sight (Fossen's path following): the vehicle aims at the point `lookahead` ahead
/// of its foot on the leg, so its angle to the leg is `atan(offset / lookahead)` and the
/// offset decays with a time constant of about `lookahead / speed` near the leg. The point
/// never lies beyond the leg's end: within a look-ahead of the waypoint the vehicle aims at
/// the waypoint itself (an avoidance that ends close before it would otherwise send the
/// vehicle past it off the line). The track
/// force `F_a + F_p` keeps its horizontal size; in the vertical plane its slope is set to
/// that angle (plus the leg's own climb or dive). Repulsion is added to it as in the paper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackConfig {
    /// On or off; left out: as the profile says.
    pub enabled: Option<bool>,
    /// The vertical look-ahead, m. Default 40 m: a 13 s time constant at 3 m/s; a vehicle
    /// 40 m above the paper's 35 deg dive aims 45 deg below the leg (then the pitch limit).
    pub vertical_lookahead_m: f64,
    /// The horizontal look-ahead, m. Default 40 m: a 13 s time constant, and a vehicle 40 m
    /// beside the track heads back at 45 deg.
    pub horizontal_lookahead_m: f64,
    /// Whether the layer sets the heading too; `false`: only the pitch, the heading stays the
    /// paper's. Default `true`.
    pub horizontal: bool,
}

impl Default for TrackConfig {
    fn default() -> Self {
        TrackConfig {
            enabled: None,
            vertical_lookahead_m: 40.0,
            horizontal_lookahead_m: 40.0,
            horizontal: true,
        }
    }
}

impl TrackConfig {
    /// Checks the values.
    pub fn validate(&self) -> Result<(), PlannerConfigError> {
        check(
            "track.vertical_lookahead_m",
            self.vertical_lookahead_m,
            0.0,
            true,
            "finite and > 0",
        )?;
        check(
            "track.horizontal_lookahead_m",
            self.horizontal_lookahead_m,
            0.0,
            true,
            "finite and > 0",
        )
    }
}
