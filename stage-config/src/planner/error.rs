//! [`PlannerConfigError`]: why a planner configuration was refused, naming the key.

use thiserror::Error;

use super::terms::FuzzyError;

/// Why a [`PlannerConfig`](super::PlannerConfig) was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlannerConfigError {
    /// The track needs at least one leg.
    #[error("`waypoints_m` needs at least 2 waypoints, got {count}")]
    TooFewWaypoints {
        /// How many waypoints there were.
        count: usize,
    },
    /// A waypoint coordinate is NaN or infinite.
    #[error("`waypoints_m[{index}]` = {value:?} is not finite")]
    NonFiniteWaypoint {
        /// Index of the waypoint.
        index: usize,
        /// The waypoint as given.
        value: [f64; 3],
    },
    /// Two consecutive waypoints coincide, so the leg between them has no direction.
    #[error("`waypoints_m[{index}]` and `waypoints_m[{}]` coincide: a leg needs a length", index + 1)]
    DuplicateWaypoint {
        /// Index of the first of the two waypoints.
        index: usize,
    },
    /// A scalar is NaN, infinite or outside its range.
    #[error("`{field}` = {value} is invalid: it must be {requirement}")]
    InvalidValue {
        /// The key, as in the launch file (`algorithm.` prefix for algorithm keys).
        field: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
    /// A setting of the algorithm (named by its key) is NaN, infinite or out of range.
    #[error("`{key}` = {value} is invalid: it must be {requirement}")]
    InvalidSetting {
        /// The key, as in the launch file's planner section (e.g.
        /// `algorithm.horizontal.d_alpha_m`).
        key: String,
        /// The value given.
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
    /// A term set or rule base of the fuzzy MVFF was refused (the error names the key).
    #[error(transparent)]
    Fuzzy(#[from] FuzzyError),
    /// The avoidance onset lies inside the vehicle's own circle.
    #[error(
        "`avoidance_radius_m` = {avoidance_radius_m} must exceed `vehicle_radius_m` = \
         {vehicle_radius_m}"
    )]
    AvoidanceInsideVehicle {
        /// The avoidance radius given, m.
        avoidance_radius_m: f64,
        /// The vehicle radius given, m.
        vehicle_radius_m: f64,
    },
}
