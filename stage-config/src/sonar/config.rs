//! The launch file's `[sonar]` section: [`SonarConfig`], [`SonarModel`] and the realistic
//! sensor's and tracker's tunables, [`RealisticConfig`], validated once by
//! [`SonarConfig::validate`].

use super::limits::{MAX_RADIUS_M, MAX_SPEED_MPS};
use serde::{Deserialize, Serialize};

/// The sensor model, chosen in the launch file's `[sonar]` section by `model = "..."`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum SonarModel {
    /// Exact positions and velocities of every obstacle whose surface is within `range_m` of
    /// the vehicle (the paper's assumption).
    Ideal {
        /// Sensor range, m: an obstacle is reported while the distance from the vehicle to its
        /// sphere's surface is at most this.
        range_m: f64,
    },
    /// A forward-looking sonar with limited range and field of view, a scan rate, noise, missed
    /// detections and false alarms, followed by a multi-target tracker.
    Realistic(RealisticConfig),
}

/// The `[sonar]` section of a launch file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SonarConfig {
    pub model: SonarModel,
}

impl Default for SonarConfig {
    /// The ideal sensor with a range well beyond the paper's avoidance circle, so that an
    /// obstacle is known before it matters.
    fn default() -> Self {
        SonarConfig {
            model: SonarModel::Ideal { range_m: 300.0 },
        }
    }
}

/// The tunables of `model = "realistic"`; every key may be left out and takes the default
/// below. The defaults describe a forward-looking obstacle-avoidance sonar on a 5 m AUV (the
/// class of a low-frequency 3D FLS) and a tracker for slow, non-manoeuvring obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RealisticConfig {
    // --- The sensor ---
    /// Maximum range, m: an obstacle is detectable while the near surface of its sphere is at
    /// most this far. Default 300 m: a low-frequency obstacle-avoidance FLS, twice the
    /// planner's 150 m avoidance radius, so an obstacle is tracked well before it matters.
    pub max_range_m: f64,
    /// Half the horizontal field of view about the nose, deg. Default 60 (a 120 deg sector).
    pub half_fov_horizontal_deg: f64,
    /// Half the vertical field of view about the nose, deg. Default 20 (a 40 deg sector).
    pub half_fov_vertical_deg: f64,
    /// Scans per second, Hz; a scan happens on the first control cycle at or after each scan
    /// time `n / scan_rate_hz`. Default 2 Hz: a 300 m ping takes 0.4 s of two-way travel.
    pub scan_rate_hz: f64,
    /// Standard deviation of the measured range, m. Default 0.5 m.
    pub range_std_m: f64,
    /// Standard deviation of the measured azimuth, deg. Default 0.5 deg (about a third of a
    /// 1.5 deg beam).
    pub azimuth_std_deg: f64,
    /// Standard deviation of the measured elevation, deg. Default 0.5 deg.
    pub elevation_std_deg: f64,
    /// Probability that an obstacle in view is detected in a scan. Default 0.9.
    pub detection_probability: f64,
    /// Mean number of false alarms per scan (Poisson), uniform over the volume of the field of
    /// view. Default 0.5.
    pub false_alarms_per_scan: f64,
    /// Radius reported with a false alarm, m. Default 1 m (a clutter blob).
    pub false_alarm_radius_m: f64,
    /// Seed of the sensor's random numbers; the same seed gives the same run bit for bit.
    /// Default 1.
    pub seed: u64,

    // --- The tracker ---
    /// Spectral density of the white acceleration of the constant-velocity model, per axis,
    /// m^2/s^3. Default 0.001: about 0.1 m/s of unmodelled velocity change in 10 s, for
    /// obstacles in steady transit (other vehicles, drifting objects); the velocity estimate is
    /// then good enough for a track to coast a minute behind the vehicle within a few metres.
    /// A manoeuvring obstacle needs more (it is lost and re-acquired otherwise).
    pub process_noise_psd_m2ps3: f64,
    /// Standard deviation of each velocity component of a new track, m/s. Default 5 m/s
    /// (about 10 knots, beyond what this scenario's obstacles do).
    pub initial_velocity_std_mps: f64,
    /// Probability that a true detection falls inside its track's gate (chi-square, 3 degrees of
    /// freedom, on the innovation). Default 0.999 (threshold 16.27).
    pub gate_probability: f64,
    /// Hits (M) among the first `confirm_window` scans in view that confirm a track. Default 3.
    pub confirm_hits: u32,
    /// Scans in view (N) in which a tentative track must collect `confirm_hits`; it is deleted
    /// as soon as it no longer can. Default 4.
    pub confirm_window: u32,
    /// Consecutive misses in view (K) that delete a confirmed track. Default 5 (2.5 s at 2 Hz;
    /// with Pd 0.9 a live track loses 5 in a row once in 10^5 scans).
    pub delete_misses: u32,
    /// A track not updated for this long is deleted wherever it is (out of view it only
    /// coasts), s. Default 60 s.
    pub max_coast_s: f64,
    /// Most tracks held at once; detections beyond it start no track (counted). Default 32.
    pub max_tracks: u32,
}

impl Default for RealisticConfig {
    fn default() -> Self {
        RealisticConfig {
            max_range_m: 300.0,
            half_fov_horizontal_deg: 60.0,
            half_fov_vertical_deg: 20.0,
            scan_rate_hz: 2.0,
            range_std_m: 0.5,
            azimuth_std_deg: 0.5,
            elevation_std_deg: 0.5,
            detection_probability: 0.9,
            false_alarms_per_scan: 0.5,
            false_alarm_radius_m: 1.0,
            seed: 1,
            process_noise_psd_m2ps3: 0.001,
            initial_velocity_std_mps: 5.0,
            gate_probability: 0.999,
            confirm_hits: 3,
            confirm_window: 4,
            delete_misses: 5,
            max_coast_s: 60.0,
            max_tracks: 32,
        }
    }
}

/// Why a `[sonar]` section was refused; every message starts with the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SonarConfigError {
    #[error("{key} must be {requirement}, not {value}")]
    OutOfRange {
        key: &'static str,
        requirement: &'static str,
        value: String,
    },
    #[error("confirm_hits must be at most confirm_window ({window}), not {hits}")]
    HitsBeyondWindow { hits: u32, window: u32 },
}

/// Longest range a sonar may be given, m.
const MAX_RANGE_LIMIT_M: f64 = 100_000.0;
/// Largest angular noise accepted, deg: beyond it the linearised measurement covariance no
/// longer describes the error.
const MAX_ANGLE_STD_DEG: f64 = 10.0;
/// Longest window of the M-of-N confirmation (the hit history is a bit set).
const MAX_CONFIRM_WINDOW: u32 = 32;

fn in_range(
    key: &'static str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    requirement: &'static str,
) -> Result<(), SonarConfigError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(SonarConfigError::OutOfRange {
            key,
            requirement,
            value: value.to_string(),
        })
    }
}

fn count_in_range(
    key: &'static str,
    value: u32,
    low: u32,
    high: u32,
    requirement: &'static str,
) -> Result<(), SonarConfigError> {
    if (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(SonarConfigError::OutOfRange {
            key,
            requirement,
            value: value.to_string(),
        })
    }
}

impl SonarConfig {
    /// Checks every key; the first bad one is named in the error.
    pub fn validate(&self) -> Result<(), SonarConfigError> {
        match &self.model {
            SonarModel::Ideal { range_m } => {
                in_range("range_m", *range_m, |v| v > 0.0, "a positive finite number")
            }
            SonarModel::Realistic(c) => c.validate(),
        }
    }
}

impl RealisticConfig {
    /// Checks every key; the first bad one is named in the error.
    pub fn validate(&self) -> Result<(), SonarConfigError> {
        in_range(
            "max_range_m",
            self.max_range_m,
            |v| v > 0.0 && v <= MAX_RANGE_LIMIT_M,
            "in (0, 100000]",
        )?;
        in_range(
            "half_fov_horizontal_deg",
            self.half_fov_horizontal_deg,
            |v| v > 0.0 && v <= 180.0,
            "in (0, 180]",
        )?;
        in_range(
            "half_fov_vertical_deg",
            self.half_fov_vertical_deg,
            |v| v > 0.0 && v <= 90.0,
            "in (0, 90]",
        )?;
        in_range(
            "scan_rate_hz",
            self.scan_rate_hz,
            |v| v > 0.0 && v <= 1000.0,
            "in (0, 1000]",
        )?;
        in_range(
            "range_std_m",
            self.range_std_m,
            |v| v > 0.0 && v <= self.max_range_m,
            "positive and at most max_range_m",
        )?;
        for (key, value) in [
            ("azimuth_std_deg", self.azimuth_std_deg),
            ("elevation_std_deg", self.elevation_std_deg),
        ] {
            in_range(
                key,
                value,
                |v| v > 0.0 && v <= MAX_ANGLE_STD_DEG,
                "in (0, 10]",
            )?;
        }
        in_range(
            "detection_probability",
            self.detection_probability,
            |v| v > 0.0 && v <= 1.0,
            "in (0, 1]",
        )?;
        in_range(
            "false_alarms_per_scan",
            self.false_alarms_per_scan,
            |v| (0.0..=100.0).contains(&v),
            "in [0, 100]",
        )?;
        in_range(
            "false_alarm_radius_m",
            self.false_alarm_radius_m,
            |v| v > 0.0 && v <= MAX_RADIUS_M,
            "in (0, 10000]",
        )?;
        // A seed above i64::MAX cannot be written in TOML, which the supervisor uses to hand
        // the section to the sonar process.
        if self.seed > i64::MAX as u64 {
            return Err(SonarConfigError::OutOfRange {
                key: "seed",
                requirement: "at most 9223372036854775807",
                value: self.seed.to_string(),
            });
        }
        in_range(
            "process_noise_psd_m2ps3",
            self.process_noise_psd_m2ps3,
            |v| (0.0..=1000.0).contains(&v),
            "in [0, 1000]",
        )?;
        in_range(
            "initial_velocity_std_mps",
            self.initial_velocity_std_mps,
            |v| v > 0.0 && v <= MAX_SPEED_MPS,
            "in (0, 100]",
        )?;
        in_range(
            "gate_probability",
            self.gate_probability,
            |v| v > 0.0 && v < 1.0,
            "in (0, 1)",
        )?;
        count_in_range(
            "confirm_window",
            self.confirm_window,
            1,
            MAX_CONFIRM_WINDOW,
            "in 1..=32",
        )?;
        count_in_range(
            "confirm_hits",
            self.confirm_hits,
            1,
            MAX_CONFIRM_WINDOW,
            "in 1..=32",
        )?;
        if self.confirm_hits > self.confirm_window {
            return Err(SonarConfigError::HitsBeyondWindow {
                hits: self.confirm_hits,
                window: self.confirm_window,
            });
        }
        count_in_range("delete_misses", self.delete_misses, 1, 1000, "in 1..=1000")?;
        in_range(
            "max_coast_s",
            self.max_coast_s,
            |v| v > 0.0 && v <= 86_400.0,
            "in (0, 86400]",
        )?;
        count_in_range("max_tracks", self.max_tracks, 1, 1024, "in 1..=1024")?;
        Ok(())
    }
}
