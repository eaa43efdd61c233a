//! The obstacle estimator: what the planner knows of the obstacles.
//!
//! [`SonarConfig`] (the launch file's `[sonar]` section) selects the model; [`Sonar`] turns
//! the vehicle's [`VehiclePose`] and the world's ground truth ([`TruthObstacle`]s) of one
//! control cycle into [`TrackEstimate`]s and counts what it refused ([`RejectCounts`]).
//! [`SonarModel::Ideal`] is the paper's assumption that obstacle positions are sensed in real
//! time: every obstacle whose sphere comes within the sensor range is reported exactly, with
//! its true velocity and a zero covariance. [`SonarModel::Realistic`] ([`RealisticConfig`]) is
//! a forward-looking sonar ([`SensorModel`]: range, field of view about the nose, scan rate,
//! range and bearing noise, missed detections, false alarms, seeded randomness) followed by a
//! multi-target [`Tracker`] (a constant-velocity Kalman filter [`CvFilter`] per track,
//! chi-square gating, global nearest neighbour association by [`assign`], M-of-N confirmation,
//! deletion after K misses in view), which publishes its tracks every cycle, predicted between
//! scans. Bad numbers in the truth, the pose, the time, a detection or a track are refused and
//! counted, never passed on. Pure computation: no IPC, clock or files.

mod assignment;
mod config;
mod filter;
mod geometry;
mod sensor;
mod stage;
pub mod stats;
mod tracker;

#[cfg(test)]
mod tests;

pub use assignment::assign;
pub use config::{RealisticConfig, SonarConfig, SonarConfigError, SonarModel};
pub use filter::{process_noise, transition, CvFilter, FilterError, Innovation};
pub use geometry::{measurement_covariance, FieldOfView, Polar, VehiclePose};
pub use sensor::{Detection, SensorModel};
pub use stage::SonarStage;
pub use tracker::{detection_is_valid, Tracker, TrackerSettings, MAX_DETECTION_VARIANCE_M2};

use nalgebra::Vector3;

/// Largest coordinate accepted anywhere (truth, pose, detection), m.
pub const MAX_ABS_POSITION_M: f64 = 1.0e6;
/// Largest obstacle speed accepted in the truth, m/s.
pub const MAX_SPEED_MPS: f64 = 100.0;
/// Largest obstacle radius accepted, m.
pub const MAX_RADIUS_M: f64 = 1.0e4;
/// Latest simulation time accepted, s (about 30 years): beyond it a prediction would overflow.
pub const MAX_TIME_S: f64 = 1.0e9;
/// Scan times are met within this fraction of a scan period, so that a cycle time computed as
/// `k * period` with rounding error still counts as "at" the scan time.
const SCAN_TIME_TOLERANCE: f64 = 1e-6;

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

    fn add(&self, other: &RejectCounts) -> RejectCounts {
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

#[derive(Debug, Clone)]
enum Estimator {
    Ideal {
        range_m: f64,
        /// When each obstacle id was first reported, s of simulation time.
        first_seen_s: Vec<(u32, f64)>,
    },
    Realistic(Box<Realistic>),
}

/// The sonar model, the tracker and the scan schedule.
#[derive(Debug, Clone)]
struct Realistic {
    sensor: SensorModel,
    tracker: Tracker,
    scan_rate_hz: f64,
    /// Index `n` of the next scan time `n / scan_rate_hz`; `None` before the first scan.
    next_scan: Option<u64>,
    /// Time and vehicle position of the last good cycle.
    last_time_s: Option<f64>,
    last_position_m: Vector3<f64>,
}

impl Realistic {
    fn update(
        &mut self,
        rejected: &mut RejectCounts,
        time_s: f64,
        pose: &VehiclePose,
        truth: &[TruthObstacle],
        capacity: usize,
    ) -> Vec<TrackEstimate> {
        let time_ok = time_s.is_finite()
            && time_s.abs() <= MAX_TIME_S
            && self.last_time_s.is_none_or(|last| time_s >= last);
        if !time_ok {
            rejected.times += 1;
            let at = self.last_time_s.unwrap_or(0.0);
            return self.tracker.estimates(at, &self.last_position_m, capacity);
        }
        self.last_time_s = Some(time_s);
        if !pose.is_valid() {
            rejected.vehicle_states += 1;
            return self
                .tracker
                .estimates(time_s, &self.last_position_m, capacity);
        }
        self.last_position_m = pose.position_m;
        // Scan n is due from time n / rate; the tolerance absorbs rounding in k * period.
        let phase = (time_s * self.scan_rate_hz + SCAN_TIME_TOLERANCE).floor();
        let phase = if phase > 0.0 { phase as u64 } else { 0 };
        if self.next_scan.is_none_or(|n| phase >= n) {
            let (detections, dropped) = self.sensor.scan(pose, truth);
            rejected.detections += dropped;
            self.tracker
                .scan(time_s, pose, self.sensor.field_of_view(), &detections);
            self.next_scan = Some(phase.saturating_add(1));
        }
        self.tracker.estimates(time_s, &pose.position_m, capacity)
    }
}

/// The estimator's state across cycles.
#[derive(Debug, Clone)]
pub struct Sonar {
    config: SonarConfig,
    estimator: Estimator,
    /// What this layer refused (truth, pose, time); the tracker counts the rest.
    rejected: RejectCounts,
}

impl Sonar {
    pub fn new(config: SonarConfig) -> Result<Sonar, SonarConfigError> {
        config.validate()?;
        let estimator = match &config.model {
            SonarModel::Ideal { range_m } => Estimator::Ideal {
                range_m: *range_m,
                first_seen_s: Vec::new(),
            },
            SonarModel::Realistic(c) => Estimator::Realistic(Box::new(Realistic {
                sensor: SensorModel::new(c)?,
                tracker: Tracker::new(TrackerSettings::from_config(c)?),
                scan_rate_hz: c.scan_rate_hz,
                next_scan: None,
                last_time_s: None,
                last_position_m: Vector3::zeros(),
            })),
        };
        Ok(Sonar {
            config,
            estimator,
            rejected: RejectCounts::default(),
        })
    }

    pub fn config(&self) -> &SonarConfig {
        &self.config
    }

    /// Everything refused so far.
    pub fn rejected(&self) -> RejectCounts {
        match &self.estimator {
            Estimator::Ideal { .. } => self.rejected,
            Estimator::Realistic(r) => self.rejected.add(r.tracker.rejected()),
        }
    }

    /// The estimates at simulation time `time_s` for a vehicle at `pose`, at most `capacity` of
    /// them. Invalid truth entries are refused and counted.
    ///
    /// Ideal: every obstacle within range, nearest first (the pose's attitude is not used); a
    /// non-finite time or position gives nothing and is counted.
    /// Realistic: a scan when `time_s` has reached the next scan time, then every track
    /// predicted to `time_s`, confirmed and coasting ones first, nearest first. A time that is
    /// not finite, beyond [`MAX_TIME_S`] or goes back, or an invalid pose, skips the scan (a
    /// due scan waits for the next good cycle) and is counted; the tracks are then reported at
    /// the last good time (bad time) or at `time_s` (bad pose).
    pub fn update(
        &mut self,
        time_s: f64,
        pose: &VehiclePose,
        truth: &[TruthObstacle],
        capacity: usize,
    ) -> Vec<TrackEstimate> {
        let valid: Vec<TruthObstacle> = truth.iter().filter(|o| o.is_valid()).copied().collect();
        self.rejected.truth_entries += (truth.len() - valid.len()) as u64;
        match &mut self.estimator {
            Estimator::Ideal {
                range_m,
                first_seen_s,
            } => {
                if !time_s.is_finite() {
                    self.rejected.times += 1;
                    return Vec::new();
                }
                if !pose.position_m.iter().all(|v| v.is_finite()) {
                    self.rejected.vehicle_states += 1;
                    return Vec::new();
                }
                ideal(
                    *range_m,
                    first_seen_s,
                    time_s,
                    &pose.position_m,
                    &valid,
                    capacity,
                )
            }
            Estimator::Realistic(r) => r.update(&mut self.rejected, time_s, pose, &valid, capacity),
        }
    }
}

/// The paper's ideal sensor: every obstacle whose surface is within `range_m`, exact.
fn ideal(
    range_m: f64,
    first_seen_s: &mut Vec<(u32, f64)>,
    time_s: f64,
    vehicle_m: &Vector3<f64>,
    truth: &[TruthObstacle],
    capacity: usize,
) -> Vec<TrackEstimate> {
    let mut seen: Vec<(f64, TrackEstimate)> = truth
        .iter()
        .filter_map(|o| {
            let surface_m = (o.position_m - vehicle_m).norm() - o.radius_m;
            (surface_m <= range_m).then_some((surface_m, o))
        })
        .map(|(surface_m, o)| {
            let first = match first_seen_s.iter().find(|(i, _)| *i == o.id) {
                Some((_, t)) => *t,
                None => {
                    first_seen_s.push((o.id, time_s));
                    time_s
                }
            };
            (
                surface_m,
                TrackEstimate {
                    id: o.id,
                    status: TrackStatus::Confirmed,
                    position_m: o.position_m,
                    velocity_mps: o.velocity_mps,
                    radius_m: o.radius_m,
                    age_s: time_s - first,
                    covariance: [[0.0; 6]; 6],
                },
            )
        })
        .collect();
    seen.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.id.cmp(&b.1.id)));
    seen.into_iter().take(capacity).map(|(_, t)| t).collect()
}
