//! The bounds beyond which a number the estimator is given is refused as corrupt
//! ([`MAX_ABS_POSITION_M`], [`MAX_SPEED_MPS`], [`MAX_RADIUS_M`], [`MAX_TIME_S`]); the
//! `[sonar]` section's checks hold its radii and speeds to the same bounds.

/// Largest coordinate accepted anywhere (truth, pose, detection), m.
pub const MAX_ABS_POSITION_M: f64 = 1.0e6;
/// Largest obstacle speed accepted in the truth, m/s.
pub const MAX_SPEED_MPS: f64 = 100.0;
/// Largest obstacle radius accepted, m.
pub const MAX_RADIUS_M: f64 = 1.0e4;
/// Latest simulation time accepted, s (about 30 years): beyond it a prediction would overflow.
pub const MAX_TIME_S: f64 = 1.0e9;
