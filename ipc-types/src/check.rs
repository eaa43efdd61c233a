//! Validation of received samples: a consumer never acts on a non-finite number, a count
//! beyond capacity or a number beyond what the vehicle and its world can show
//! ([`MAX_COORDINATE_M`], [`MAX_SPEED_MPS`], [`MAX_RATE_RADPS`], angles, fins).

use crate::samples::{
    Actuators, FinCommand, Guidance, Header, NavState, Obstacle, ObstacleTracks, ObstacleTruth,
    RunControl, StageTiming, SupervisorEvent, Track,
};
use crate::MAX_OBSTACLES;

/// No fin of a vehicle of this class deflects beyond 45 degrees: a larger commanded angle is a
/// corrupt sample, whatever limit the launch file sets.
pub const FIN_ANGLE_SANITY_LIMIT_RAD: f64 = core::f64::consts::FRAC_PI_4;

/// No place of the run's world is farther than this from the origin of its NED frame, m: the
/// Earth's radius is 6.4e6 m, so a larger coordinate (or radius) is a corrupt sample. The bound
/// also keeps every product of two coordinates far from overflow.
pub const MAX_COORDINATE_M: f64 = 1.0e7;

/// Nothing under water moves faster than sound does in it (about 1500 m/s): a larger velocity
/// component is a corrupt sample.
pub const MAX_SPEED_MPS: f64 = 1500.0;

/// No vehicle of this class turns a full turn per second about any axis (its tightest turn
/// takes about 30 s): a larger body rate is a corrupt sample.
pub const MAX_RATE_RADPS: f64 = core::f64::consts::TAU;

/// Why a sample was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleError {
    #[error("field `{0}` is not finite")]
    NotFinite(&'static str),
    #[error("count {count} exceeds the capacity {capacity}")]
    CountTooLarge { count: u32, capacity: usize },
    #[error("field `{field}` = {value} is out of range")]
    OutOfRange { field: &'static str, value: f64 },
}

/// A sample that can check itself.
pub trait Validate {
    /// `Ok` when every number is finite and within its range, and every count within capacity.
    fn validate(&self) -> Result<(), SampleError>;
}

fn finite(field: &'static str, values: &[f64]) -> Result<(), SampleError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(SampleError::NotFinite(field))
    }
}

/// Every value finite and of magnitude at most `max`.
fn bounded(field: &'static str, values: &[f64], max: f64) -> Result<(), SampleError> {
    finite(field, values)?;
    match values.iter().find(|v| v.abs() > max) {
        Some(value) => Err(SampleError::OutOfRange {
            field,
            value: *value,
        }),
        None => Ok(()),
    }
}

fn within(count: u32) -> Result<usize, SampleError> {
    if count as usize <= MAX_OBSTACLES {
        Ok(count as usize)
    } else {
        Err(SampleError::CountTooLarge {
            count,
            capacity: MAX_OBSTACLES,
        })
    }
}

impl Validate for Header {
    fn validate(&self) -> Result<(), SampleError> {
        finite("header.sim_time_s", &[self.sim_time_s])
    }
}

impl Validate for NavState {
    fn validate(&self) -> Result<(), SampleError> {
        self.header.validate()?;
        bounded("position_m", &self.position_m, MAX_COORDINATE_M)?;
        // Roll and yaw are wrapped to [-pi, pi], pitch lies within [-pi/2, pi/2] (zyx Euler).
        let [roll, pitch, yaw] = self.euler_rad;
        bounded("euler_rad", &[roll, yaw], core::f64::consts::PI)?;
        bounded("euler_rad", &[pitch], core::f64::consts::FRAC_PI_2)?;
        bounded("velocity_body_mps", &self.velocity_body_mps, MAX_SPEED_MPS)?;
        bounded("velocity_ned_mps", &self.velocity_ned_mps, MAX_SPEED_MPS)?;
        bounded("rates_body_radps", &self.rates_body_radps, MAX_RATE_RADPS)?;
        bounded(
            "fins",
            &[self.rudder_rad, self.stern_rad],
            FIN_ANGLE_SANITY_LIMIT_RAD,
        )?;
        finite("propeller_radps", &[self.propeller_radps])
    }
}

impl Validate for Obstacle {
    fn validate(&self) -> Result<(), SampleError> {
        bounded("obstacle.position_m", &self.position_m, MAX_COORDINATE_M)?;
        bounded("obstacle.velocity_mps", &self.velocity_mps, MAX_SPEED_MPS)?;
        bounded("obstacle.radius_m", &[self.radius_m], MAX_COORDINATE_M)?;
        if self.radius_m < 0.0 {
            return Err(SampleError::OutOfRange {
                field: "obstacle.radius_m",
                value: self.radius_m,
            });
        }
        Ok(())
    }
}

impl Validate for ObstacleTruth {
    fn validate(&self) -> Result<(), SampleError> {
        self.header.validate()?;
        let n = within(self.count)?;
        self.obstacles[..n].iter().try_for_each(Validate::validate)
    }
}

impl Validate for Track {
    fn validate(&self) -> Result<(), SampleError> {
        bounded("track.position_m", &self.position_m, MAX_COORDINATE_M)?;
        bounded("track.velocity_mps", &self.velocity_mps, MAX_SPEED_MPS)?;
        bounded("track.radius_m", &[self.radius_m], MAX_COORDINATE_M)?;
        finite("track.age_s", &[self.age_s])?;
        for row in &self.covariance {
            finite("track.covariance", row)?;
        }
        if self.radius_m < 0.0 {
            return Err(SampleError::OutOfRange {
                field: "track.radius_m",
                value: self.radius_m,
            });
        }
        Ok(())
    }
}

impl Validate for ObstacleTracks {
    fn validate(&self) -> Result<(), SampleError> {
        self.header.validate()?;
        let n = within(self.count)?;
        self.tracks[..n].iter().try_for_each(Validate::validate)
    }
}

impl Validate for Guidance {
    fn validate(&self) -> Result<(), SampleError> {
        self.header.validate()?;
        within(self.obstacle_count)?;
        bounded(
            "heading_cmd_rad",
            &[self.heading_cmd_rad],
            core::f64::consts::PI,
        )?;
        finite("pitch_cmd_rad", &[self.pitch_cmd_rad])?;
        if self.pitch_cmd_rad.abs() > core::f64::consts::FRAC_PI_2 {
            return Err(SampleError::OutOfRange {
                field: "pitch_cmd_rad",
                value: self.pitch_cmd_rad,
            });
        }
        finite("alpha", &self.alpha)?;
        finite("beta", &self.beta)?;
        finite("gamma_horizontal", &self.gamma_horizontal)?;
        finite("gamma_vertical", &self.gamma_vertical)?;
        finite("obstacle_distance_m", &self.obstacle_distance_m)?;
        finite("force_attract", &self.force_attract)?;
        finite("force_track", &self.force_track)?;
        finite("force_repulse", &self.force_repulse)?;
        finite("resultant", &self.resultant)?;
        finite(
            "cross_track_m",
            &[self.cross_track_m, self.distance_to_waypoint_m],
        )
    }
}

impl Validate for Actuators {
    fn validate(&self) -> Result<(), SampleError> {
        self.header.validate()?;
        bounded(
            "fins",
            &[
                self.rudder_rad,
                self.stern_rad,
                self.rudder_demand_rad,
                self.stern_demand_rad,
            ],
            FIN_ANGLE_SANITY_LIMIT_RAD,
        )?;
        finite("propeller_radps", &[self.propeller_radps])?;
        bounded(
            "speed_reference_mps",
            &[self.speed_reference_mps],
            MAX_SPEED_MPS,
        )
    }
}

impl Validate for FinCommand {
    fn validate(&self) -> Result<(), SampleError> {
        self.header.validate()?;
        finite("rudder_cmd_rad", &[self.rudder_cmd_rad])?;
        finite("stern_cmd_rad", &[self.stern_cmd_rad])?;
        finite("errors", &[self.heading_error_rad, self.pitch_error_rad])?;
        for (field, value) in [
            ("rudder_cmd_rad", self.rudder_cmd_rad),
            ("stern_cmd_rad", self.stern_cmd_rad),
        ] {
            if value.abs() > FIN_ANGLE_SANITY_LIMIT_RAD {
                return Err(SampleError::OutOfRange { field, value });
            }
        }
        Ok(())
    }
}

impl Validate for StageTiming {
    fn validate(&self) -> Result<(), SampleError> {
        self.header.validate()
    }
}

impl Validate for SupervisorEvent {
    fn validate(&self) -> Result<(), SampleError> {
        self.header.validate()?;
        finite("value", &[self.value])
    }
}

impl Validate for RunControl {
    fn validate(&self) -> Result<(), SampleError> {
        self.header.validate()
    }
}
