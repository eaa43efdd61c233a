//! The search's resolutions and bounds ([`SearchConfig`]), their documented defaults and
//! their validation.

use serde::{Deserialize, Serialize};

use super::encounter::{require, EncounterError};

/// The search's resolutions and bounds. `Default` is the documented search of the
/// [module docs](super).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SearchConfig {
    /// Integration and evaluation step of a manoeuvre, s. Default 0.25 s (the distance is
    /// minimised over each step, not sampled; halving it moves results by < 0.01 m, and the
    /// cost of a search is proportional to 1 / step).
    pub time_step_s: f64,
    /// Largest heading change of the first turn, either way, rad. Default pi (reversing
    /// course).
    pub max_turn_angle_rad: f64,
    /// Largest heading change of the second turn, either way, rad; 0 searches single turns
    /// only. Default pi.
    pub max_second_turn_angle_rad: f64,
    /// Spacing of the heading changes of the grid, rad. Default 30 deg.
    pub turn_angle_step_rad: f64,
    /// Slowest turn searched, as a fraction of the maximum turn rate, in (0, 1]. Default 0.25
    /// (a quarter-rate turn; slower ones only delay the avoidance).
    pub min_turn_rate_fraction: f64,
    /// Number of turn-rate fractions of the grid, evenly from `min_turn_rate_fraction` to 1
    /// (1: full rate only). Default 2.
    pub turn_rate_levels: usize,
    /// Number of target pitches of the grid on each side of level, evenly to
    /// `max_pitch_rad`, besides the nominal pitch (0: hold the nominal pitch only, in the
    /// refinement too). Default 2.
    pub pitch_levels: usize,
    /// Number of best grid points the pattern search starts from. Default 4.
    pub refine_starts: usize,
    /// The pattern search stops after this many halvings of its steps. Default 6.
    pub refine_halvings: u32,
    /// Most evaluations of one pattern search. Default 1000.
    pub refine_max_evaluations: usize,
    /// [`first_seen`](super::first_seen) scans the relative motion of each obstacle in steps of
    /// at most this distance, m. Default 0.5 m.
    pub view_scan_step_m: f64,
    /// [`first_seen`](super::first_seen) locates the first sighting to this time, s, by
    /// bisection. Default 1 ms.
    pub view_time_tolerance_s: f64,
}

/// Default grid spacing of the heading changes, deg.
const DEFAULT_TURN_ANGLE_STEP_DEG: f64 = 30.0;

impl Default for SearchConfig {
    fn default() -> Self {
        SearchConfig {
            time_step_s: 0.25,
            max_turn_angle_rad: std::f64::consts::PI,
            max_second_turn_angle_rad: std::f64::consts::PI,
            turn_angle_step_rad: DEFAULT_TURN_ANGLE_STEP_DEG.to_radians(),
            min_turn_rate_fraction: 0.25,
            turn_rate_levels: 2,
            pitch_levels: 2,
            refine_starts: 4,
            refine_halvings: 6,
            refine_max_evaluations: 1000,
            view_scan_step_m: 0.5,
            view_time_tolerance_s: 1e-3,
        }
    }
}

impl SearchConfig {
    /// `Ok` when the step, the angle spacing, the scan step and tolerance are positive, the
    /// angle bounds not negative, the rate fraction in (0, 1] and there is a grid point to
    /// start from.
    pub fn validate(&self) -> Result<(), EncounterError> {
        let positive = |v: f64| v > 0.0;
        require("time_step_s", self.time_step_s, positive, "positive")?;
        require(
            "max_turn_angle_rad",
            self.max_turn_angle_rad,
            |v| v >= 0.0,
            "not negative",
        )?;
        require(
            "max_second_turn_angle_rad",
            self.max_second_turn_angle_rad,
            |v| v >= 0.0,
            "not negative",
        )?;
        require(
            "turn_angle_step_rad",
            self.turn_angle_step_rad,
            positive,
            "positive",
        )?;
        require(
            "min_turn_rate_fraction",
            self.min_turn_rate_fraction,
            |v| v > 0.0 && v <= 1.0,
            "in (0, 1]",
        )?;
        require(
            "turn_rate_levels",
            self.turn_rate_levels as f64,
            |v| v >= 1.0,
            "at least 1",
        )?;
        require(
            "refine_starts",
            self.refine_starts as f64,
            |v| v >= 1.0,
            "at least 1",
        )?;
        require(
            "view_scan_step_m",
            self.view_scan_step_m,
            positive,
            "positive",
        )?;
        require(
            "view_time_tolerance_s",
            self.view_time_tolerance_s,
            positive,
            "positive",
        )
    }
}
