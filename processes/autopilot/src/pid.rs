//! One PID loop with derivative on the measured rate, output saturation, output rate limit and
//! conditional-integration anti-windup: [`Pid`].

use auv_stage_config::autopilot::LoopConfig;

/// Wraps an angle to (-pi, pi].
pub use auv_vocabulary::wrap_angle_rad;

/// What one [`Pid::update`] computed, for logs and tests.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PidTerms {
    /// `kp * error`, rad.
    pub proportional: f64,
    /// The integral term after this update, rad.
    pub integral: f64,
    /// `-kd * rate`, rad.
    pub derivative: f64,
    /// `proportional + integral + derivative` before any limit, rad.
    pub unlimited: f64,
    /// The output after saturation and rate limit, rad.
    pub output: f64,
    /// Whether the integral was held this update (anti-windup).
    pub integral_held: bool,
}

/// A PID loop driving one fin.
///
/// `u = kp e + I - kd rate`, `I` the integral of `ki e dt`; then `u` is saturated at
/// `+-output_limit` and the change from the previous output is clamped at `+-rate_limit dt`.
///
/// - **Derivative on the measured rate**: for a command that is constant between updates,
///   `d(e)/dt = -rate`, so `-kd rate` is the derivative term without differentiating the
///   error: no derivative kick when the command steps, no noise amplification by numerical
///   differentiation, and the gyro's rate is used directly.
/// - **Anti-windup, conditional integration (clamping)**: the integral is advanced by
///   `ki e dt` only if the output is not limited (by saturation or by the rate limit), or if
///   the new increment drives the unlimited output back toward the limited one. While a large
///   step saturates the fin, the integral is frozen instead of accumulating error that would
///   have to be unwound by overshooting. In addition the integral itself is clamped at
///   `+-output_limit` (it can never ask for more than full fin on its own).
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    config: LoopConfig,
    limit_rad: f64,
    rate_limit_radps: f64,
    integral_rad: f64,
    output_rad: f64,
}

impl Pid {
    /// A loop at rest: zero integral, zero output. `config` is assumed validated (see
    /// [`crate::AutopilotConfig::validate`]).
    pub fn new(config: LoopConfig) -> Pid {
        Pid {
            limit_rad: config.output_limit_deg.to_radians(),
            rate_limit_radps: config.rate_limit_dps.to_radians(),
            config,
            integral_rad: 0.0,
            output_rad: 0.0,
        }
    }

    /// The last output, rad.
    pub fn output_rad(&self) -> f64 {
        self.output_rad
    }

    /// The integral term, rad.
    pub fn integral_rad(&self) -> f64 {
        self.integral_rad
    }

    /// Back to rest: zero integral, zero output.
    /// Starts the loop from `output_rad` (clamped to the limit) as its last output, so the first
    /// command moves from there at most at the rate limit: a bumpless start from where the fin
    /// stands, after a restart.
    pub fn start_from(&mut self, output_rad: f64) {
        if output_rad.is_finite() {
            self.output_rad = output_rad.clamp(-self.limit_rad, self.limit_rad);
        }
    }

    pub fn reset(&mut self) {
        self.integral_rad = 0.0;
        self.output_rad = 0.0;
    }

    /// One update with `error_rad` (command - measured), the measured rate of the controlled
    /// angle and the time since the last update (`dt_s > 0`, finite; the caller checks).
    pub fn update(&mut self, error_rad: f64, rate_radps: f64, dt_s: f64) -> PidTerms {
        let c = &self.config;
        let proportional = c.kp * error_rad;
        let derivative = -c.kd_s * rate_radps;
        let increment = c.ki_per_s * error_rad * dt_s;
        let candidate = (self.integral_rad + increment).clamp(-self.limit_rad, self.limit_rad);

        let unlimited = proportional + candidate + derivative;
        let saturated = unlimited.clamp(-self.limit_rad, self.limit_rad);
        let max_change = self.rate_limit_radps * dt_s;
        let output = self.output_rad + (saturated - self.output_rad).clamp(-max_change, max_change);

        // Conditional integration: hold the integral when the output is limited and the
        // increment pushes the unlimited output further beyond the limited one.
        let excess = unlimited - output;
        let integral_held = excess != 0.0 && excess * increment > 0.0;
        if !integral_held {
            self.integral_rad = candidate;
        }
        self.output_rad = output;
        PidTerms {
            proportional,
            integral: self.integral_rad,
            derivative,
            unlimited,
            output,
            integral_held,
        }
    }
}
