//! The sonar's configuration: the launch file's `[sonar]` section [`SonarConfig`], the model it
//! selects ([`SonarModel`]: the ideal sensor or a [`RealisticConfig`] sonar and tracker), its
//! validation ([`SonarConfigError`]) and the bounds beyond which a number is refused as corrupt
//! ([`MAX_ABS_POSITION_M`], [`MAX_SPEED_MPS`], [`MAX_RADIUS_M`], [`MAX_TIME_S`]), which the
//! configuration's checks and the estimator share.
//!
//! The sensor model and the tracker these numbers configure are `auv-sonar`'s, which re-exports
//! every item here at its own root.

mod config;
mod limits;

pub use config::{RealisticConfig, SonarConfig, SonarConfigError, SonarModel};
pub use limits::{MAX_ABS_POSITION_M, MAX_RADIUS_M, MAX_SPEED_MPS, MAX_TIME_S};

#[cfg(test)]
mod tests;
