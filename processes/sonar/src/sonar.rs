//! [`Sonar`]: the estimator's state across cycles, the ideal sensor or the realistic one (the
//! sonar model, the tracker and the scan schedule).

use crate::estimate::{RejectCounts, TrackEstimate, TrackStatus, TruthObstacle};
use crate::geometry::VehiclePose;
use crate::sensor::SensorModel;
use crate::tracker::{Tracker, TrackerSettings};
use auv_stage_config::sonar::{SonarConfig, SonarConfigError, SonarModel, MAX_TIME_S};
use nalgebra::Vector3;

/// Scan times are met within this fraction of a scan period, so that a cycle time computed as
/// `k * period` with rounding error still counts as "at" the scan time.
const SCAN_TIME_TOLERANCE: f64 = 1e-6;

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
