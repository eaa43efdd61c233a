//! What the estimator is given and gives: the truth of an obstacle ([`TruthObstacle`]), the
//! estimate of one ([`TrackEstimate`], its [`TrackStatus`]) and the counts of what it refused
//! ([`RejectCounts`]).

use auv_stage_config::sonar::{MAX_ABS_POSITION_M, MAX_RADIUS_M, MAX_SPEED_MPS};
use nalgebra::Vector3;

/// An obstacle as the world knows it (ground truth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthObstacle {
    pub id: u32,
    pub position_m: Vector3<f64>,
    pub velocity_mps: Vector3<f64>,
    pub radius_m: f64,
}

impl TruthObstacle {
    /// Every number finite, the position within [`MAX_ABS_POSITION_M`], the speed at most
    /// [`MAX_SPEED_MPS`] and the radius in (0, [`MAX_RADIUS_M`]].
    pub fn is_valid(&self) -> bool {
        self.position_m
            .iter()
            .all(|v| v.is_finite() && v.abs() <= MAX_ABS_POSITION_M)
            && self.velocity_mps.iter().all(|v| v.is_finite())
            && self.velocity_mps.norm() <= MAX_SPEED_MPS
            && self.radius_m.is_finite()
            && self.radius_m > 0.0
            && self.radius_m <= MAX_RADIUS_M
    }
}

/// A track's standing, published as `ipc_types::track_status`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackStatus {
    /// Seen, not yet confirmed; the planner ignores it.
    Tentative,
    /// Confirmed and updated by the last scan.
    Confirmed,
    /// Confirmed, but the last scan missed it or did not see its place: predicted only.
    Coasting,
}

/// What the estimator reports of one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackEstimate {
    /// The obstacle's truth id (ideal model) or the track's id (realistic model, from 1, never
    /// reused).
    pub id: u32,
    pub status: TrackStatus,
    /// Centre, NED, m.
    pub position_m: Vector3<f64>,
    /// Velocity, NED, m/s.
    pub velocity_mps: Vector3<f64>,
    /// Radius of the obstacle's sphere, m.
    pub radius_m: f64,
    /// Time since the obstacle was first reported, s.
    pub age_s: f64,
    /// Covariance of (position, velocity), row-major, m^2, m^2/s and (m/s)^2; zero for the
    /// ideal sensor.
    pub covariance: [[f64; 6]; 6],
}

impl TrackEstimate {
    /// Every number finite.
    pub fn is_finite(&self) -> bool {
        self.position_m
            .iter()
            .chain(self.velocity_mps.iter())
            .chain([self.radius_m, self.age_s].iter())
            .chain(self.covariance.iter().flatten())
            .all(|v| v.is_finite())
    }
}

/// Counts of what the estimator refused, since its start.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RejectCounts {
    /// Truth entries with a non-finite or out-of-range number.
    pub truth_entries: u64,
    /// Detections refused (non-finite, out of range, bad covariance, non-positive range).
    pub detections: u64,
    /// Cycles whose vehicle pose was not finite or out of range.
    pub vehicle_states: u64,
    /// Cycles whose time was not finite or went back.
    pub times: u64,
    /// Tracks dropped because their state or covariance stopped being finite and positive
    /// definite.
    pub diverged_tracks: u64,
    /// Detections that started no track because `max_tracks` were held.
    pub track_limit: u64,
}

impl RejectCounts {
    /// The sum of every count.
    pub fn total(&self) -> u64 {
        self.truth_entries
            + self.detections
            + self.vehicle_states
            + self.times
            + self.diverged_tracks
            + self.track_limit
    }

    pub(crate) fn add(&self, other: &RejectCounts) -> RejectCounts {
        RejectCounts {
            truth_entries: self.truth_entries + other.truth_entries,
            detections: self.detections + other.detections,
            vehicle_states: self.vehicle_states + other.vehicle_states,
            times: self.times + other.times,
            diverged_tracks: self.diverged_tracks + other.diverged_tracks,
            track_limit: self.track_limit + other.track_limit,
        }
    }
}
