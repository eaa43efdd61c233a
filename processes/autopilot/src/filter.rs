//! Command shaping: [`ReferenceFilter`], a critically damped second-order reference model with a
//! rate limit, between the planner's command and a PID loop.

use crate::pid::wrap_angle_rad;
use auv_stage_config::autopilot::CommandFilter;

/// Internal integration step of the reference model, s. At the 1 rad/s natural frequency of
/// the default filter this is 0.01 rad per step: semi-implicit Euler is then accurate to well
/// under 0.1 % of the step.
pub const REFERENCE_SUBSTEP_S: f64 = 0.01;

/// The filter tolerates this much of a substep in `ceil(dt / REFERENCE_SUBSTEP_S)`.
const SUBSTEP_COUNT_TOLERANCE: f64 = 1e-9;

/// `r'' = wn^2 (command - r) - 2 wn r'`, with `|r'|` clamped at the rate limit: the reference
/// `r` the loop tracks moves smoothly (bounded rate and acceleration) to a command that steps.
///
/// For an angle (`wrapping`), the filter goes the short way round: the command is taken as
/// `r + wrap(command - r)` and the reported reference is wrapped to (-pi, pi].
///
/// The reference starts at the measured angle and rate the first time it is used (and after
/// [`ReferenceFilter::reset`]), so a large error at start-up is shaped too.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceFilter {
    config: CommandFilter,
    wrapping: bool,
    rate_limit_radps: f64,
    /// (reference, reference rate), rad and rad/s; `None` until the first update.
    state: Option<(f64, f64)>,
}

impl ReferenceFilter {
    /// A filter for a heading-like angle (`wrapping`) or a pitch-like one.
    pub fn new(config: CommandFilter, wrapping: bool) -> ReferenceFilter {
        ReferenceFilter {
            rate_limit_radps: config.rate_limit_dps.to_radians(),
            config,
            wrapping,
            state: None,
        }
    }

    /// Forget the reference; the next update starts from the measurement.
    pub fn reset(&mut self) {
        self.state = None;
    }

    /// The reference after advancing `dt_s` toward `command_rad`, rad (or the command itself
    /// when the filter is disabled). `measured_*` seed the reference on the first update.
    pub fn update(
        &mut self,
        command_rad: f64,
        measured_rad: f64,
        measured_rate_radps: f64,
        dt_s: f64,
    ) -> f64 {
        if !self.config.enabled {
            return command_rad;
        }
        let limit = self.rate_limit_radps;
        let (mut r, mut rate) = self
            .state
            .unwrap_or((measured_rad, measured_rate_radps.clamp(-limit, limit)));
        let target = if self.wrapping {
            r + wrap_angle_rad(command_rad - r)
        } else {
            command_rad
        };
        let wn = self.config.natural_frequency_radps;
        let substeps = (dt_s / REFERENCE_SUBSTEP_S - SUBSTEP_COUNT_TOLERANCE)
            .ceil()
            .max(1.0);
        let h = dt_s / substeps;
        // `substeps` is dt / 0.01 s for a control period, a small integer.
        for _ in 0..substeps as u64 {
            let acceleration = wn * wn * (target - r) - 2.0 * wn * rate;
            rate = (rate + acceleration * h).clamp(-limit, limit);
            r += rate * h;
        }
        if self.wrapping {
            r = wrap_angle_rad(r);
        }
        self.state = Some((r, rate));
        r
    }
}
