//! [`Situation`]: what an algorithm may look at to choose the magnitudes of one cycle.

use crate::geometry::{ObstacleGeometry, TrackGeometry};
use crate::input::VehicleInput;

/// What an algorithm may look at to choose the magnitudes of one cycle.
#[derive(Debug, Clone, Copy)]
pub struct Situation<'a> {
    /// The vehicle's (finite) state.
    pub vehicle: &'a VehicleInput,
    /// The vehicle relative to the current leg.
    pub track: &'a TrackGeometry,
    /// The obstacles inside the avoidance onset, at most [`MAX_OBSTACLES`](crate::MAX_OBSTACLES).
    pub obstacles: &'a [ObstacleGeometry],
}
