//! The two loops together: [`Autopilot`], its [`AutopilotInput`] and [`AutopilotOutput`].

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::filter::ReferenceFilter;
use crate::pid::{wrap_angle_rad, Pid};
use auv_stage_config::autopilot::{AutopilotConfig, AutopilotConfigError};

/// The longest time between two updates [`Autopilot::step`] accepts, s. The control period is
/// a fraction of a second; a longer gap means the caller lost track of time.
pub const AUTOPILOT_MAX_STEP_S: f64 = 10.0;

/// What the autopilot acts on each cycle: the planner's commands and the navigation solution.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutopilotInput {
    /// Heading command psi_d, rad (any value; the error is wrapped).
    pub heading_cmd_rad: f64,
    /// Pitch command theta_d, rad, positive nose up.
    pub pitch_cmd_rad: f64,
    /// Measured yaw psi, rad.
    pub yaw_rad: f64,
    /// Measured pitch theta, rad, positive nose up.
    pub pitch_rad: f64,
    /// Measured rate of the heading, rad/s: the body yaw rate r, or better the Euler rate
    /// `psi_dot` (see [`AutopilotInput::from_body_rates`]).
    pub yaw_rate_radps: f64,
    /// Measured rate of the pitch, rad/s: the body pitch rate q, or better the Euler rate
    /// `theta_dot`.
    pub pitch_rate_radps: f64,
}

impl AutopilotInput {
    /// An input from the navigation solution's zyx Euler angles `[roll, pitch, yaw]` and body
    /// rates `[p, q, r]`, with the rates turned into the Euler-angle rates the loops
    /// differentiate: `theta_dot = q cos(phi) - r sin(phi)`,
    /// `psi_dot = (q sin(phi) + r cos(phi)) / cos(theta)`.
    ///
    /// With zero roll these are `q` and `r / cos(theta)`. In a turn the vehicle rolls (about
    /// 10 deg at full rudder) and `r sin(phi)` is a large part of `q`: feeding `q` itself to the
    /// pitch loop's derivative term would bias the stern plane for as long as the turn lasts.
    pub fn from_body_rates(
        heading_cmd_rad: f64,
        pitch_cmd_rad: f64,
        euler_rad: [f64; 3],
        rates_body_radps: [f64; 3],
    ) -> AutopilotInput {
        let [_, pitch, yaw] = euler_rad;
        let [_, pitch_rate, yaw_rate] = auv_vocabulary::euler_rates(euler_rad, rates_body_radps);
        AutopilotInput {
            heading_cmd_rad,
            pitch_cmd_rad,
            yaw_rad: yaw,
            pitch_rad: pitch,
            yaw_rate_radps: yaw_rate,
            pitch_rate_radps: pitch_rate,
        }
    }
}

/// The fin commands, in the NPS AUV II convention (positive rudder turns to port, positive
/// stern plane pitches the nose down), within the configured limits.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct AutopilotOutput {
    /// Rudder command, rad.
    pub rudder_cmd_rad: f64,
    /// Stern-plane command, rad.
    pub stern_cmd_rad: f64,
    /// Heading error the rudder acted on, `wrap(heading_ref - yaw)`, rad in (-pi, pi].
    pub heading_error_rad: f64,
    /// Pitch error the stern plane acted on, `pitch_ref - pitch`, rad.
    pub pitch_error_rad: f64,
    /// The shaped heading command the rudder loop tracked, rad in (-pi, pi] (the raw command,
    /// wrapped, when the heading filter is disabled).
    pub heading_ref_rad: f64,
    /// The shaped pitch command the stern loop tracked, rad.
    pub pitch_ref_rad: f64,
}

/// Why an [`Autopilot::step`] was refused. Nothing changes.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StepError {
    #[error(
        "autopilot step length {0} s must be finite, positive and at most {max} s",
        max = AUTOPILOT_MAX_STEP_S
    )]
    BadDt(f64),
    #[error("autopilot input `{field}` is {value}, not a finite number")]
    InputNotFinite { field: &'static str, value: f64 },
}

/// The paper's course-keeping controller: a rudder PID on heading error and a stern-plane PID
/// on pitch error, independent of each other.
#[derive(Debug, Clone, PartialEq)]
pub struct Autopilot {
    config: AutopilotConfig,
    rudder: Pid,
    stern: Pid,
    heading_filter: ReferenceFilter,
    pitch_filter: ReferenceFilter,
}

impl Autopilot {
    /// Both loops at rest (zero integral, zero fin). Refuses an invalid config.
    pub fn new(config: AutopilotConfig) -> Result<Autopilot, AutopilotConfigError> {
        config.validate()?;
        Ok(Autopilot {
            rudder: Pid::new(config.rudder),
            stern: Pid::new(config.stern),
            heading_filter: ReferenceFilter::new(config.heading_filter, true),
            pitch_filter: ReferenceFilter::new(config.pitch_filter, false),
            config,
        })
    }

    /// Starts both loops from the fins' present angles (a bumpless start after a restart).
    pub fn start_from_fins(&mut self, rudder_rad: f64, stern_rad: f64) {
        self.rudder.start_from(rudder_rad);
        self.stern.start_from(stern_rad);
    }

    /// The configuration in use.
    pub fn config(&self) -> &AutopilotConfig {
        &self.config
    }

    /// The rudder loop (for its integral and last output).
    pub fn rudder_loop(&self) -> &Pid {
        &self.rudder
    }

    /// The stern-plane loop.
    pub fn stern_loop(&self) -> &Pid {
        &self.stern
    }

    /// Both loops back to rest, both filters restarted from the next measurement.
    pub fn reset(&mut self) {
        self.rudder.reset();
        self.stern.reset();
        self.heading_filter.reset();
        self.pitch_filter.reset();
    }

    /// One control update, `dt_s` after the previous one (the time the rate limit and the
    /// integral use). Refuses a non-positive or non-finite `dt_s` and non-finite inputs, and
    /// then leaves both loops unchanged.
    pub fn step(&mut self, input: AutopilotInput, dt_s: f64) -> Result<AutopilotOutput, StepError> {
        if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= AUTOPILOT_MAX_STEP_S) {
            return Err(StepError::BadDt(dt_s));
        }
        for (field, value) in [
            ("heading_cmd_rad", input.heading_cmd_rad),
            ("pitch_cmd_rad", input.pitch_cmd_rad),
            ("yaw_rad", input.yaw_rad),
            ("pitch_rad", input.pitch_rad),
            ("yaw_rate_radps", input.yaw_rate_radps),
            ("pitch_rate_radps", input.pitch_rate_radps),
        ] {
            if !value.is_finite() {
                return Err(StepError::InputNotFinite { field, value });
            }
        }
        let heading_ref_rad = wrap_angle_rad(self.heading_filter.update(
            input.heading_cmd_rad,
            input.yaw_rad,
            input.yaw_rate_radps,
            dt_s,
        ));
        let pitch_ref_rad = self.pitch_filter.update(
            input.pitch_cmd_rad,
            input.pitch_rad,
            input.pitch_rate_radps,
            dt_s,
        );
        let heading_error_rad = wrap_angle_rad(heading_ref_rad - input.yaw_rad);
        let pitch_error_rad = pitch_ref_rad - input.pitch_rad;
        let rudder = self
            .rudder
            .update(heading_error_rad, input.yaw_rate_radps, dt_s);
        let stern = self
            .stern
            .update(pitch_error_rad, input.pitch_rate_radps, dt_s);
        Ok(AutopilotOutput {
            rudder_cmd_rad: rudder.output,
            stern_cmd_rad: stern.output,
            heading_error_rad,
            pitch_error_rad,
            heading_ref_rad,
            pitch_ref_rad,
        })
    }
}
