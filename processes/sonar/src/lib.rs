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
//!
//! The configuration and the bounds on a number ([`MAX_RADIUS_M`] and the others) are data,
//! defined in `auv-stage-config` so that reading a launch file needs no estimator, and
//! re-exported here.

mod assignment;
mod estimate;
mod filter;
mod geometry;
mod sensor;
mod sonar;
mod stage;
pub mod stats;
mod tracker;

#[cfg(test)]
mod tests;

pub use assignment::assign;
pub use auv_stage_config::sonar::{
    RealisticConfig, SonarConfig, SonarConfigError, SonarModel, MAX_ABS_POSITION_M, MAX_RADIUS_M,
    MAX_SPEED_MPS, MAX_TIME_S,
};
pub use estimate::{RejectCounts, TrackEstimate, TrackStatus, TruthObstacle};
pub use filter::{process_noise, transition, CvFilter, FilterError, Innovation};
pub use geometry::{measurement_covariance, FieldOfView, Polar, VehiclePose};
pub use sensor::{Detection, SensorModel};
pub use sonar::Sonar;
pub use stage::SonarStage;
pub use tracker::{detection_is_valid, Tracker, TrackerSettings, MAX_DETECTION_VARIANCE_M2};
