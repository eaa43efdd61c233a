//! The multi-target tracker, [`Tracker`]: a [`CvFilter`] per track, chi-square gating on the
//! innovation, global nearest neighbour association ([`assign`]) on the cost
//! `d^2 + ln det S`, M-of-N confirmation, deletion after K consecutive misses in view or after
//! `max_coast_s` without an update anywhere.
//!
//! A track's life: every unassigned valid detection starts a tentative track (position from the
//! detection with its covariance, velocity zero with `initial_velocity_std_mps`). A scan in
//! which the track's predicted sphere is in view ([`FieldOfView::sees_sphere`]) is an
//! opportunity: a hit when a detection is assigned to it, a miss otherwise; a scan with the
//! track out of view is neither, and the track coasts. A tentative track is confirmed once it
//! has `confirm_hits` hits among its first `confirm_window` opportunities and deleted as soon as
//! it can no longer reach them; a confirmed track is deleted after `delete_misses` consecutive
//! misses. Any track not updated for `max_coast_s` is deleted. Status: tentative until
//! confirmed; then confirmed when the last scan updated it, coasting otherwise.

use crate::assignment::assign;
use crate::filter::CvFilter;
use crate::geometry::{FieldOfView, VehiclePose};
use crate::sensor::Detection;
use crate::stats::chi_square_quantile;
use crate::{RejectCounts, TrackEstimate, TrackStatus, MAX_ABS_POSITION_M, MAX_RADIUS_M};
use auv_stage_config::sonar::{RealisticConfig, SonarConfigError};
use nalgebra::Vector3;

/// Largest variance of a detection's position accepted, m^2 (a 10 km standard deviation).
pub const MAX_DETECTION_VARIANCE_M2: f64 = 1.0e8;

/// The tracker's tunables, from [`RealisticConfig`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerSettings {
    pub process_noise_psd_m2ps3: f64,
    pub initial_velocity_std_mps: f64,
    /// Gate on the normalised innovation squared (3 dof).
    pub gate_distance2: f64,
    pub confirm_hits: u32,
    pub confirm_window: u32,
    pub delete_misses: u32,
    pub max_coast_s: f64,
    pub max_tracks: usize,
}

impl TrackerSettings {
    /// The settings of `config`, which is validated first.
    pub fn from_config(config: &RealisticConfig) -> Result<TrackerSettings, SonarConfigError> {
        config.validate()?;
        Ok(TrackerSettings {
            process_noise_psd_m2ps3: config.process_noise_psd_m2ps3,
            initial_velocity_std_mps: config.initial_velocity_std_mps,
            gate_distance2: chi_square_quantile(3.0, config.gate_probability),
            confirm_hits: config.confirm_hits,
            confirm_window: config.confirm_window,
            delete_misses: config.delete_misses,
            max_coast_s: config.max_coast_s,
            max_tracks: config.max_tracks as usize,
        })
    }
}

#[derive(Debug, Clone)]
struct Track {
    id: u32,
    /// The estimate at `time_s`, the last scan that saw the track through.
    filter: CvFilter,
    time_s: f64,
    radius_m: f64,
    created_s: f64,
    last_hit_s: f64,
    confirmed: bool,
    /// Hits and opportunities while tentative.
    hits: u32,
    opportunities: u32,
    /// Consecutive misses in view.
    misses: u32,
    /// Whether the last scan updated the track.
    hit_last_scan: bool,
}

/// The tracks and their bookkeeping.
#[derive(Debug, Clone)]
pub struct Tracker {
    settings: TrackerSettings,
    tracks: Vec<Track>,
    next_id: u32,
    last_scan_s: Option<f64>,
    rejected: RejectCounts,
}

/// Whether `d` is fit to use: finite, in range, with a symmetric positive definite covariance of
/// sane size.
pub fn detection_is_valid(d: &Detection) -> bool {
    let position_ok = d
        .position_m
        .iter()
        .all(|v| v.is_finite() && v.abs() <= MAX_ABS_POSITION_M);
    let radius_ok = d.radius_m.is_finite() && d.radius_m > 0.0 && d.radius_m <= MAX_RADIUS_M;
    let c = &d.covariance_m2;
    let covariance_ok = c.iter().all(|v| v.is_finite())
        && c.diagonal().iter().all(|v| *v <= MAX_DETECTION_VARIANCE_M2)
        && (c - c.transpose()).abs().max() <= 1e-9 * c.abs().max()
        && c.cholesky().is_some();
    position_ok && radius_ok && covariance_ok
}

impl Tracker {
    pub fn new(settings: TrackerSettings) -> Tracker {
        Tracker {
            settings,
            tracks: Vec::new(),
            next_id: 1,
            last_scan_s: None,
            rejected: RejectCounts::default(),
        }
    }

    /// What was refused so far.
    pub fn rejected(&self) -> &RejectCounts {
        &self.rejected
    }

    /// Number of tracks held, tentative ones included.
    pub fn len(&self) -> usize {
        self.tracks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }

    /// One scan at `time_s` from `pose` with the sonar's `fov`: predict, gate, associate,
    /// update, confirm, delete and start tracks. A time before the last scan or not finite, or an
    /// invalid pose, refuses the whole scan; an invalid detection is dropped; each is counted.
    pub fn scan(
        &mut self,
        time_s: f64,
        pose: &VehiclePose,
        fov: &FieldOfView,
        detections: &[Detection],
    ) {
        if !time_s.is_finite() || self.last_scan_s.is_some_and(|t| time_s < t) {
            self.rejected.times += 1;
            return;
        }
        if !pose.is_valid() {
            self.rejected.vehicle_states += 1;
            return;
        }
        self.last_scan_s = Some(time_s);
        let detections: Vec<&Detection> = detections
            .iter()
            .filter(|d| {
                let ok = detection_is_valid(d);
                if !ok {
                    self.rejected.detections += 1;
                }
                ok
            })
            .collect();
        let q = self.settings.process_noise_psd_m2ps3;

        // Predict to the scan.
        let before = self.tracks.len();
        self.tracks.retain_mut(|t| {
            t.filter = t.filter.predicted(time_s - t.time_s, q);
            t.time_s = time_s;
            t.hit_last_scan = false;
            t.filter.is_healthy()
        });
        self.rejected.diverged_tracks += (before - self.tracks.len()) as u64;

        // Gate and associate.
        let gate = self.settings.gate_distance2;
        let cost: Vec<Vec<Option<f64>>> = self
            .tracks
            .iter()
            .map(|t| {
                detections
                    .iter()
                    .map(|d| {
                        t.filter
                            .innovation(&d.position_m, &d.covariance_m2)
                            .filter(|i| i.distance2 <= gate)
                            .map(|i| i.distance2 + i.ln_det)
                    })
                    .collect()
            })
            .collect();
        let assignment = assign(&cost, detections.len());
        let mut used = vec![false; detections.len()];
        let mut diverged = vec![false; self.tracks.len()];
        for (i, track) in self.tracks.iter_mut().enumerate() {
            let in_view = fov.sees_sphere(pose, &track.filter.position_m(), track.radius_m);
            match assignment[i] {
                Some(j) => {
                    used[j] = true;
                    let d = detections[j];
                    if track
                        .filter
                        .update(&d.position_m, &d.covariance_m2)
                        .is_err()
                    {
                        diverged[i] = true;
                        continue;
                    }
                    track.radius_m = d.radius_m;
                    track.last_hit_s = time_s;
                    track.hit_last_scan = true;
                    track.misses = 0;
                    if !track.confirmed {
                        track.hits += 1;
                        track.opportunities += 1;
                    }
                }
                None if in_view => {
                    track.misses += 1;
                    if !track.confirmed {
                        track.opportunities += 1;
                    }
                }
                None => {}
            }
            if !track.confirmed && track.hits >= self.settings.confirm_hits {
                track.confirmed = true;
            }
        }

        // Delete.
        let s = self.settings;
        let mut index = 0;
        self.tracks.retain(|t| {
            let bad = diverged[index];
            index += 1;
            if bad {
                return false;
            }
            let hopeless = !t.confirmed
                && t.hits + s.confirm_window.saturating_sub(t.opportunities) < s.confirm_hits;
            let lost = t.confirmed && t.misses >= s.delete_misses;
            let stale = time_s - t.last_hit_s > s.max_coast_s;
            !(hopeless || lost || stale)
        });
        self.rejected.diverged_tracks += diverged.iter().filter(|d| **d).count() as u64;

        // Start tracks from the detections no track took.
        for (d, _) in detections.iter().zip(&used).filter(|(_, u)| !**u) {
            if self.tracks.len() >= self.settings.max_tracks {
                self.rejected.track_limit += 1;
                continue;
            }
            let filter = CvFilter::from_measurement(
                &d.position_m,
                &d.covariance_m2,
                self.settings.initial_velocity_std_mps,
            );
            if !filter.is_healthy() {
                self.rejected.diverged_tracks += 1;
                continue;
            }
            let id = self.next_id;
            self.next_id = self.next_id.checked_add(1).unwrap_or(1);
            self.tracks.push(Track {
                id,
                filter,
                time_s,
                radius_m: d.radius_m,
                created_s: time_s,
                last_hit_s: time_s,
                confirmed: self.settings.confirm_hits <= 1,
                hits: 1,
                opportunities: 1,
                misses: 0,
                hit_last_scan: true,
            });
        }
    }

    /// The tracks predicted to `time_s` (not before their last scan), at most `capacity`:
    /// confirmed and coasting ones first, then tentative, each nearest to `vehicle_m` first.
    /// A track whose prediction is not finite and positive definite is dropped and counted;
    /// every number returned is finite.
    pub fn estimates(
        &mut self,
        time_s: f64,
        vehicle_m: &Vector3<f64>,
        capacity: usize,
    ) -> Vec<TrackEstimate> {
        let q = self.settings.process_noise_psd_m2ps3;
        let mut out: Vec<(bool, f64, TrackEstimate)> = Vec::with_capacity(self.tracks.len());
        let before = self.tracks.len();
        self.tracks.retain(|t| {
            let dt = if time_s.is_finite() {
                (time_s - t.time_s).max(0.0)
            } else {
                0.0
            };
            let predicted = t.filter.predicted(dt, q);
            let estimate = TrackEstimate {
                id: t.id,
                status: match (t.confirmed, t.hit_last_scan) {
                    (false, _) => TrackStatus::Tentative,
                    (true, true) => TrackStatus::Confirmed,
                    (true, false) => TrackStatus::Coasting,
                },
                position_m: predicted.position_m(),
                velocity_mps: predicted.velocity_mps(),
                radius_m: t.radius_m,
                age_s: t.time_s + dt - t.created_s,
                covariance: std::array::from_fn(|i| {
                    std::array::from_fn(|j| predicted.covariance[(i, j)])
                }),
            };
            if !(predicted.is_healthy() && estimate.is_finite()) {
                return false;
            }
            let distance = (estimate.position_m - vehicle_m).norm();
            let distance = if distance.is_finite() { distance } else { 0.0 };
            out.push((
                estimate.status == TrackStatus::Tentative,
                distance,
                estimate,
            ));
            true
        });
        self.rejected.diverged_tracks += (before - self.tracks.len()) as u64;
        out.sort_by(|a, b| {
            a.0.cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.id.cmp(&b.2.id))
        });
        out.into_iter().take(capacity).map(|(_, _, e)| e).collect()
    }

    #[cfg(test)]
    pub(crate) fn corrupt_first_track(&mut self, covariance_scale: f64) {
        if let Some(t) = self.tracks.first_mut() {
            t.filter.covariance[(0, 0)] *= covariance_scale;
            t.filter.covariance[(3, 3)] *= covariance_scale;
        }
    }
}
