//! auv-autopilot: the paper's course-keeping controller (section 5). [`Autopilot`] runs two
//! independent PID loops, the rudder on heading error and the stern plane on pitch error, each
//! a [`Pid`] with output saturation, output rate limit and anti-windup, behind an optional
//! command-shaping [`ReferenceFilter`]. It takes an [`AutopilotInput`] (the planner's heading
//! and pitch commands and the measured attitude and rates) and returns an [`AutopilotOutput`]
//! (rudder and stern-plane commands). [`AutopilotConfig`] holds the tunables; its `Default` is
//! the paper's gains and limits. Pure computation: no clock, no IO, no dependency on the plant.
//!
//! # The loops
//!
//! | loop       | error                            | Kp (rad/rad) | Kd (s) | Ki (1/s) | limit  | rate     |
//! |------------|----------------------------------|--------------|--------|----------|--------|----------|
//! | rudder     | `wrap(psi_ref - psi)`, (-pi, pi] | -1.3         | -2.7   | -0.0001  | 23 deg | 10 deg/s |
//! | stern plane| `theta_ref - theta`              | -7           | -4.3   | -0.013   | 23 deg | 10 deg/s |
//!
//! `fin = Kp e + Ki integral(e) - Kd rate`, saturated, then slew-limited (see [`Pid`]).
//!
//! - **Derivative on the measured rate**, not on the error: the planner's commands step (an
//!   obstacle enters the avoidance sphere), and differentiating the error would kick the fin
//!   to its stop on every step. For a command constant between updates `d(e)/dt = -rate`, so
//!   `-Kd rate` is the same damping without the kick and without numerical differentiation.
//!   The rate is that of the controlled Euler angle; [`AutopilotInput::from_body_rates`] turns
//!   gyro rates (p, q, r) into it (in a full-rudder turn the vehicle rolls ~10 deg and `q`
//!   alone would carry `r sin(phi)`, a steady false pitch rate).
//! - **Anti-windup by conditional integration**: the integral stops while the output is
//!   limited (saturated or slew-limited) and the integration would push it further; it is
//!   also clamped at the output limit.
//! - **Heading error wrapped to (-pi, pi]**: the vehicle turns the short way.
//!
//! # Sign convention: the paper's gains fit the NPS AUV II as they are
//!
//! In the NPS AUV II model (see `auv-plant`), a positive rudder turns the vehicle to port
//! (yaw rate r < 0) and a positive stern plane pitches the nose down (q < 0). With
//! `error = command - measured`, a positive heading error (turn to starboard needed) must give a
//! negative rudder and a positive pitch error (nose up needed) a negative stern plane: negative
//! gains, which is what the paper prints. No sign is flipped. [`AutopilotConfig::validate`]
//! refuses positive gains, and the closed-loop tests fly the plant with the paper's numbers.
//!
//! # Command shaping (an addition to the paper, on by default for pitch)
//!
//! The paper's stern gains are high for a fin that slews at 10 deg/s: a raw 20 deg pitch step
//! saturates the fin, the fin cannot reverse in time and the pitch overshoots by 7.4 deg (37 %)
//! and rings (measured on the NPS AUV II plant; linearised, without the rate limit, the same
//! loop is well damped at ~2 rad/s). So the pitch command first passes a critically damped
//! second-order reference model (1 rad/s, reference rate at most 5 deg/s,
//! [`CommandFilter::PITCH_DEFAULT`]); the loop gains, limits and structure stay the paper's.
//! Pitch steps from 1 to 60 deg then settle without overshoot. The heading command is not
//! shaped by default (the rudder loop does not overshoot); both filters are configurable.
//!
//! # Measured on the plant (10 Hz control; details in the closed-loop tests)
//!
//! Heading +30 / +-90 deg: overshoot 0.04 / 0.03 deg, within 1 deg after 9.8 / 15.4 s.
//! Pitch +5 / +-20 / -35 deg: no overshoot, within 1 deg after 4.0 / 6.6 / 9.7 s, residual
//! error 0.04 / 0.17 / 0.28 deg after 40 s (the paper's small Ki removes it slowly).
//!
//! [`AutopilotProcessConfig`] is what the autopilot process is started with and
//! [`AutopilotStage`] its computation (the process's wiring is the `auv` package's
//! `src/child/autopilot.rs`).
//!
//! The configuration ([`AutopilotConfig`], [`AutopilotProcessConfig`] and their checks) is data,
//! defined in `auv-stage-config` so that reading a launch file needs no control loops, and
//! re-exported here.

mod autopilot;
mod filter;
mod pid;
mod process;

pub use autopilot::{Autopilot, AutopilotInput, AutopilotOutput, StepError, AUTOPILOT_MAX_STEP_S};
pub use auv_stage_config::autopilot::{
    AutopilotConfig, AutopilotConfigError, AutopilotProcessConfig, CommandFilter, LoopConfig,
    FIN_HARDWARE_LIMIT_DEG,
};
pub use filter::{ReferenceFilter, REFERENCE_SUBSTEP_S};
pub use pid::{wrap_angle_rad, Pid, PidTerms};
pub use process::AutopilotStage;

#[cfg(test)]
mod closed_loop;
#[cfg(test)]
mod tests;
