//! What the vehicle can do, measured from the plant: [`VehicleLimits`] (speed, turn rate and
//! turn delay, pitch limit, pitch rate and pitch delay) is what the avoidability search
//! ([`crate::avoidability`]) flies, and [`VehicleLimits::measure`] obtains it by simulating the
//! plant library (`auv_plant::Plant`) through a full-rudder and a full-stern-plane step from
//! straight running, fitting a "pure delay + constant rate" model to the recorded heading and
//! pitch. [`MeasureConfig`] holds the tunables of the measurement, [`LimitsError`] says why a
//! measurement (or a set of limits) was refused. Pure and deterministic: no clock, no IO.
//!
//! # The model
//!
//! An angle (heading or pitch) commanded to change as fast as it can is modelled as
//! `angle(t) = rate * (t - delay)` for `t > delay` (unchanged before): a dead time, then a
//! constant rate. Both numbers are fitted so that the model **never leads the vehicle**: at
//! every time the model's angle change is at most the one the plant achieved. The
//! avoidability verdict then never credits the vehicle with more than it can do, so an
//! encounter the search calls avoidable is avoidable by the real vehicle too (up to the
//! model's other approximations, listed in [`crate::avoidability`]).
//!
//! - **Turn**: at full rudder (`PlantConfig::fin_limit_deg`, stern plane at zero) the heading
//!   rate rises to a steady value (the turning circle). The rate is that steady heading rate
//!   (the heading change over the last [`MeasureConfig::steady_window_s`] of the run, divided
//!   by the window; refused unless the window before gives the same rate within
//!   [`MeasureConfig::steady_tolerance`]) and the delay is the intercept of the line of that
//!   slope that stays below every sample, `delay = max_i (t_i - heading_i / rate)`: the
//!   asymptote's time-axis intercept (`heading(t) ~ rate (t - delay)`) when the rate rises
//!   monotonically, as it does, and still below the history if it wavers at the end. The
//!   measured heading therefore stays above the model at every time. Both turn directions are
//!   flown; the slower rate and the longer delay are kept. With the default plant: 0.212 rad/s
//!   after 3.2 s. That is the heading rate `psi_dot = (q sin(phi) + r cos(phi)) / cos(theta)`,
//!   a little above the plant's documented body yaw rate `r` = 0.202 rad/s because the free
//!   vehicle pitches 13 deg nose up in the turn; the model's radius `speed / rate` = 14.2 m
//!   matches the documented 28.5 m turning diameter. In the stack the autopilot holds the
//!   pitch near level, which changes the turn (more roll, less yaw rate): flown with the
//!   paper's stern-plane gains (Kp -7, Kd -4.3 s) holding the pitch within 5 deg of level,
//!   the plant turns at 0.203 rad/s after a 2.4 s delay (measured once, by hand), which stays
//!   ahead of this open-loop model for the first 230 deg of heading change (more than any
//!   manoeuvre of the search turns in one segment), so the open-loop model is the
//!   conservative one there too.
//! - **Pitch**: at full stern plane the pitch rate does not settle (the hull's restoring moment
//!   and the loss of speed make it rise to a peak and fall again, and an open-loop vehicle
//!   loops), so there is no asymptote. Only the range of pitch the stack ever commands
//!   matters, 0 to `max_pitch_rad` (the fit range is widened to
//!   [`MeasureConfig::min_fit_pitch_rad`] when `max_pitch_rad` is smaller, so that the fit
//!   stays meaningful). The model chosen is the **steepest line through the point where the
//!   vehicle reaches the top of the fit range that stays below the measured pitch history**:
//!   with `t_top` the time the measured |pitch| reaches the top `theta_top`, the rate is
//!   `max_i (theta_top - |theta_i|) / (t_top - t_i)` over the earlier samples and the delay
//!   `t_top - theta_top / rate`. The model therefore reaches the top of the range exactly when
//!   the vehicle does, and lags it everywhere before; the delay is never negative (the chord
//!   from the start is one of the candidates). Nose up and nose down are both flown; the
//!   slower rate and the longer delay are kept. With the default plant and 45 deg:
//!   0.156 rad/s (8.9 deg/s) after 1.83 s.
//! - **Pitch rate of the stack**: the autopilot shapes every pitch command with a
//!   rate-limited reference filter (`auv_autopilot::CommandFilter::PITCH_DEFAULT`: 5 deg/s),
//!   so the stack never pitches faster than that limit even though the hull can:
//!   [`VehicleLimits::max_pitch_rate_radps`] is the **lower** of the plant's fitted rate and
//!   [`MeasureConfig::pitch_reference_rate_limit_radps`] (default 5 deg/s, the autopilot's
//!   default; this crate does not depend on the autopilot crate, so the number is configured
//!   here and must be kept in step with the autopilot's configuration). With the defaults the
//!   reference limit binds: 5 deg/s. The pitch delay stays the plant's open-loop delay at full
//!   stern plane; the autopilot's tracking lag behind the ramping reference (of the order of a
//!   second, a few degrees of pitch) is not included, because measuring it would mean flying
//!   the autopilot, which this crate does not depend on.
//!
//! Heading is yaw `psi` (from north toward east), unwrapped along the run; pitch is `theta`,
//! positive nose up. The plant's sign conventions: a positive rudder turns to port, a positive
//! stern plane pitches the nose down; both signs are flown, so the result does not depend on
//! them.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use auv_plant::{
    wrap_angle_rad, FinDemand, InitialCondition, Plant, PlantConfig, PlantConfigError, StepError,
};

/// What the avoidability search assumes the vehicle can do (see the module docs for how each
/// number is obtained and why it is conservative).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleLimits {
    /// Speed through the water the vehicle holds, m/s (`PlantConfig::surge_speed_mps`, 3 m/s
    /// by default). Constant through every manoeuvre.
    pub speed_mps: f64,
    /// Steady heading rate at full rudder, rad/s (both directions; the slower of the two).
    pub max_turn_rate_radps: f64,
    /// Dead time of the turn model, s: after a turn is ordered the heading holds for this long,
    /// then changes at the turn rate.
    pub turn_delay_s: f64,
    /// Largest |pitch| the stack commands, rad (the planner's `max_pitch_cmd_deg`); in
    /// [0, pi/2). 0 keeps the vehicle at its nominal pitch (a search without pitch).
    pub max_pitch_rad: f64,
    /// Pitch rate of the pitch model, rad/s: the lower of the plant's fitted rate over 0 to
    /// `max_pitch_rad` and the autopilot's pitch-reference rate limit.
    pub max_pitch_rate_radps: f64,
    /// Dead time of the pitch model, s.
    pub pitch_delay_s: f64,
}

/// The tunables of [`VehicleLimits::measure_with`]. `Default` is what
/// [`VehicleLimits::measure`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeasureConfig {
    /// Step of the simulation (the fin demand is held over it; the plant integrates with its
    /// own RK4 substep inside), s. Default 0.05 s: the plant's 0.01 s substeps are unchanged by
    /// it, the recorded histories are sampled finely enough for the fits (a chord over 0.05 s
    /// at 0.16 rad/s of pitch rate is 0.5 deg).
    pub step_s: f64,
    /// Length of the full-rudder run, s. Default 60 s: the plant's turn is steady after 50 s
    /// (its turning-circle test).
    pub turn_duration_s: f64,
    /// The steady turn rate is the heading change over the last `steady_window_s` of the run
    /// divided by it, s. Default 10 s.
    pub steady_window_s: f64,
    /// The turn counts as steady when the rate over the last window and over the window before
    /// it differ by at most this fraction of the rate. Default 0.01 (1 %).
    pub steady_tolerance: f64,
    /// Longest the full-stern-plane run may take to reach the top of the pitch fit range, s.
    /// Default 30 s (the default plant needs under 7 s for 45 deg).
    pub pitch_timeout_s: f64,
    /// Smallest top of the pitch fit range, rad: the pitch fit spans 0 to
    /// `max(max_pitch_rad, min_fit_pitch_rad)`. Default 10 deg (above the first second of the
    /// response, where the rate is still building up).
    pub min_fit_pitch_rad: f64,
    /// The autopilot's pitch-reference rate limit, rad/s; the stack never pitches faster.
    /// Default 5 deg/s (`auv_autopilot::CommandFilter::PITCH_DEFAULT`).
    pub pitch_reference_rate_limit_radps: f64,
}

/// Default [`MeasureConfig::min_fit_pitch_rad`], deg.
const DEFAULT_MIN_FIT_PITCH_DEG: f64 = 10.0;

impl Default for MeasureConfig {
    fn default() -> Self {
        MeasureConfig {
            step_s: 0.05,
            turn_duration_s: 60.0,
            steady_window_s: 10.0,
            steady_tolerance: 0.01,
            pitch_timeout_s: 30.0,
            min_fit_pitch_rad: DEFAULT_MIN_FIT_PITCH_DEG.to_radians(),
            pitch_reference_rate_limit_radps: auv_autopilot::CommandFilter::PITCH_DEFAULT
                .rate_limit_dps
                .to_radians(),
        }
    }
}

/// Why limits could not be measured, or a set of limits was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LimitsError {
    #[error("the plant refused its configuration: {0}")]
    Plant(#[from] PlantConfigError),
    #[error("the plant refused a step: {0}")]
    Step(#[from] StepError),
    #[error("`max_pitch_rad` is {value} rad, must be in [0, pi/2)")]
    MaxPitch { value: f64 },
    #[error("`{field}` is {value}, must be {expected}")]
    Invalid {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error(
        "the full-rudder turn is not steady after {duration_s} s: heading rate {last_radps} rad/s \
         over the last window, {previous_radps} rad/s over the one before"
    )]
    TurnNotSteady {
        duration_s: f64,
        last_radps: f64,
        previous_radps: f64,
    },
    #[error(
        "the full-stern-plane step did not reach {pitch_rad} rad of pitch within {timeout_s} s"
    )]
    PitchNotReached { pitch_rad: f64, timeout_s: f64 },
}

/// `Ok` when `value` is finite and `ok(value)`.
fn require(
    field: &'static str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    expected: &'static str,
) -> Result<(), LimitsError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(LimitsError::Invalid {
            field,
            value,
            expected,
        })
    }
}

fn check_max_pitch(max_pitch_rad: f64) -> Result<(), LimitsError> {
    if max_pitch_rad.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&max_pitch_rad) {
        Ok(())
    } else {
        Err(LimitsError::MaxPitch {
            value: max_pitch_rad,
        })
    }
}

impl MeasureConfig {
    /// `Ok` when every number is finite and positive and the steady window fits twice into the
    /// turn.
    pub fn validate(&self) -> Result<(), LimitsError> {
        let positive = |v: f64| v > 0.0;
        require("step_s", self.step_s, positive, "positive")?;
        require(
            "steady_window_s",
            self.steady_window_s,
            positive,
            "positive",
        )?;
        require(
            "turn_duration_s",
            self.turn_duration_s,
            |v| v >= 2.0 * self.steady_window_s,
            "at least twice steady_window_s",
        )?;
        require(
            "steady_tolerance",
            self.steady_tolerance,
            positive,
            "positive",
        )?;
        require(
            "pitch_timeout_s",
            self.pitch_timeout_s,
            positive,
            "positive",
        )?;
        require(
            "min_fit_pitch_rad",
            self.min_fit_pitch_rad,
            |v| v > 0.0 && v < std::f64::consts::FRAC_PI_2,
            "in (0, pi/2)",
        )?;
        require(
            "pitch_reference_rate_limit_radps",
            self.pitch_reference_rate_limit_radps,
            positive,
            "positive",
        )
    }
}

/// A "delay + constant rate" fit: `angle(t) = rate_radps * (t - delay_s)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct DelayRate {
    rate_radps: f64,
    delay_s: f64,
}

impl DelayRate {
    /// The slower rate and the longer delay of two fits (the conservative combination).
    fn weaker(self, other: DelayRate) -> DelayRate {
        DelayRate {
            rate_radps: self.rate_radps.min(other.rate_radps),
            delay_s: self.delay_s.max(other.delay_s),
        }
    }
}

/// Which angle a run records.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Axis {
    Heading,
    Pitch,
}

/// Straight running at the surge speed, level, heading north, from the origin (the model has
/// no depth or position dependence).
fn straight_running(plant: &PlantConfig) -> InitialCondition {
    InitialCondition {
        position_m: [0.0; 3],
        yaw_rad: 0.0,
        pitch_rad: 0.0,
        speed_mps: plant.surge_speed_mps,
    }
}

/// Flies `demand` from straight running and records `(t, |angle change|)` after every step
/// until `done(t, |angle|)` says stop or `max_s` passes. Heading is unwrapped.
fn fly(
    plant_config: &PlantConfig,
    demand: FinDemand,
    axis: Axis,
    step_s: f64,
    max_s: f64,
    done: impl Fn(f64) -> bool,
) -> Result<Vec<(f64, f64)>, LimitsError> {
    let mut plant = Plant::new(plant_config.clone(), straight_running(plant_config))?;
    let angle = |plant: &Plant| match axis {
        Axis::Heading => plant.state().yaw_rad(),
        Axis::Pitch => plant.state().pitch_rad(),
    };
    let start = angle(&plant);
    let mut previous = start;
    let mut change = 0.0;
    let mut history = vec![(0.0, 0.0)];
    while plant.state().time_s < max_s - step_s / 2.0 {
        plant.step(demand, step_s)?;
        let now = angle(&plant);
        change += match axis {
            Axis::Heading => wrap_angle_rad(now - previous),
            Axis::Pitch => now - previous,
        };
        previous = now;
        history.push((plant.state().time_s, change.abs()));
        if done(change.abs()) {
            break;
        }
    }
    Ok(history)
}

/// The asymptote fit of a steady turn (see the module docs).
fn fit_turn(history: &[(f64, f64)], config: &MeasureConfig) -> Result<DelayRate, LimitsError> {
    let at = |t_s: f64| -> (f64, f64) {
        // The last sample at or before `t_s` (the history starts at 0 and is sorted).
        let i = history.partition_point(|(t, _)| *t <= t_s + config.step_s / 2.0);
        history[i.saturating_sub(1)]
    };
    let (t_end, heading_end) = history.last().copied().unwrap_or_default();
    let (t_mid, heading_mid) = at(t_end - config.steady_window_s);
    let (t_start, heading_start) = at(t_mid - config.steady_window_s);
    let last_radps = (heading_end - heading_mid) / (t_end - t_mid);
    let previous_radps = (heading_mid - heading_start) / (t_mid - t_start);
    if !(last_radps > 0.0
        && (last_radps - previous_radps).abs() <= config.steady_tolerance * last_radps)
    {
        return Err(LimitsError::TurnNotSteady {
            duration_s: config.turn_duration_s,
            last_radps,
            previous_radps,
        });
    }
    // The line of that slope below every sample: the asymptote's intercept when the rate
    // rises monotonically, and still below the history when it wavers at the end.
    let delay_s = history
        .iter()
        .map(|(t, heading)| t - heading / last_radps)
        .fold(0.0, f64::max);
    Ok(DelayRate {
        rate_radps: last_radps,
        delay_s,
    })
}

/// The supporting-line fit of a pitch step up to `top_rad` (see the module docs).
fn fit_pitch(
    history: &[(f64, f64)],
    top_rad: f64,
    timeout_s: f64,
) -> Result<DelayRate, LimitsError> {
    let not_reached = LimitsError::PitchNotReached {
        pitch_rad: top_rad,
        timeout_s,
    };
    let i = history
        .iter()
        .position(|(_, pitch)| *pitch >= top_rad)
        .ok_or(not_reached.clone())?;
    if i == 0 {
        return Err(not_reached);
    }
    // The time the top is reached, interpolated between the samples around it.
    let ((t0, p0), (t1, p1)) = (history[i - 1], history[i]);
    let t_top = t0 + (t1 - t0) * (top_rad - p0) / (p1 - p0);
    let rate_radps = history[..i]
        .iter()
        .map(|(t, pitch)| (top_rad - pitch) / (t_top - t))
        .fold(0.0, f64::max);
    if !(rate_radps > 0.0 && rate_radps.is_finite()) {
        return Err(not_reached);
    }
    Ok(DelayRate {
        rate_radps,
        delay_s: (t_top - top_rad / rate_radps).max(0.0),
    })
}

impl VehicleLimits {
    /// [`VehicleLimits::measure_with`] with [`MeasureConfig::default`].
    pub fn measure(plant: &PlantConfig, max_pitch_rad: f64) -> Result<VehicleLimits, LimitsError> {
        Self::measure_with(plant, max_pitch_rad, &MeasureConfig::default())
    }

    /// Measures the limits of the vehicle `plant` describes, for a stack that commands at most
    /// `max_pitch_rad` (in [0, pi/2)): four open-loop runs from straight running at the surge
    /// speed (full rudder both ways for `turn_duration_s`, full stern plane both ways until
    /// the top of the pitch fit range) and the fits of the module docs. Deterministic; a few
    /// tens of milliseconds in release with the default plant.
    pub fn measure_with(
        plant: &PlantConfig,
        max_pitch_rad: f64,
        config: &MeasureConfig,
    ) -> Result<VehicleLimits, LimitsError> {
        check_max_pitch(max_pitch_rad)?;
        config.validate()?;
        plant.validate()?;
        let full_rad = plant.fin_limit_deg.to_radians();
        let mut turn: Option<DelayRate> = None;
        let mut pitch: Option<DelayRate> = None;
        let top_rad = max_pitch_rad.max(config.min_fit_pitch_rad);
        // The short pitch runs first, so that a pitch that cannot be reached is reported
        // before the long turns are flown.
        for sign in [1.0, -1.0] {
            let stern = FinDemand {
                rudder_rad: 0.0,
                stern_rad: sign * full_rad,
            };
            let history = fly(
                plant,
                stern,
                Axis::Pitch,
                config.step_s,
                config.pitch_timeout_s,
                |pitch| pitch >= top_rad,
            )?;
            let fit = fit_pitch(&history, top_rad, config.pitch_timeout_s)?;
            pitch = Some(pitch.map_or(fit, |p| p.weaker(fit)));
        }
        for sign in [1.0, -1.0] {
            let rudder = FinDemand {
                rudder_rad: sign * full_rad,
                stern_rad: 0.0,
            };
            let history = fly(
                plant,
                rudder,
                Axis::Heading,
                config.step_s,
                config.turn_duration_s,
                |_| false,
            )?;
            let fit = fit_turn(&history, config)?;
            turn = Some(turn.map_or(fit, |t| t.weaker(fit)));
        }
        // Both loops ran twice, so both fits are there.
        let (Some(turn), Some(pitch)) = (turn, pitch) else {
            return Err(LimitsError::PitchNotReached {
                pitch_rad: top_rad,
                timeout_s: config.pitch_timeout_s,
            });
        };
        let limits = VehicleLimits {
            speed_mps: plant.surge_speed_mps,
            max_turn_rate_radps: turn.rate_radps,
            turn_delay_s: turn.delay_s,
            max_pitch_rad,
            max_pitch_rate_radps: pitch
                .rate_radps
                .min(config.pitch_reference_rate_limit_radps),
            pitch_delay_s: pitch.delay_s,
        };
        limits.validate()?;
        Ok(limits)
    }

    /// `Ok` when the speed and both rates are finite and positive, both delays finite and not
    /// negative and `max_pitch_rad` in [0, pi/2).
    pub fn validate(&self) -> Result<(), LimitsError> {
        let positive = |v: f64| v > 0.0;
        let not_negative = |v: f64| v >= 0.0;
        require("speed_mps", self.speed_mps, positive, "positive")?;
        require(
            "max_turn_rate_radps",
            self.max_turn_rate_radps,
            positive,
            "positive",
        )?;
        require(
            "turn_delay_s",
            self.turn_delay_s,
            not_negative,
            "not negative",
        )?;
        check_max_pitch(self.max_pitch_rad)?;
        require(
            "max_pitch_rate_radps",
            self.max_pitch_rate_radps,
            positive,
            "positive",
        )?;
        require(
            "pitch_delay_s",
            self.pitch_delay_s,
            not_negative,
            "not negative",
        )
    }

    /// The radius of the model's tightest horizontal turn, m: `speed / max turn rate`.
    pub fn turn_radius_m(&self) -> f64 {
        self.speed_mps / self.max_turn_rate_radps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One measurement and the ranges its numbers must fall in (`None`: not checked), or the
    /// error it must give.
    struct Case {
        name: &'static str,
        plant: PlantConfig,
        max_pitch_deg: f64,
        config: MeasureConfig,
        expect: Expect,
    }

    enum Expect {
        Limits {
            turn_rate_radps: (f64, f64),
            turn_delay_s: (f64, f64),
            pitch_rate_radps: (f64, f64),
            pitch_delay_s: (f64, f64),
        },
        Error(fn(&LimitsError) -> bool),
    }

    /// Measures every case (each in its own thread: the plant runs are the slow part of the
    /// tests in a debug build) and checks the result; the first case is measured twice and
    /// must give the same limits (deterministic).
    fn check(cases: &[Case]) {
        let measure = |case: &Case| {
            VehicleLimits::measure_with(&case.plant, case.max_pitch_deg.to_radians(), &case.config)
        };
        let (results, again) = std::thread::scope(|scope| {
            let handles: Vec<_> = cases
                .iter()
                .map(|case| scope.spawn(move || measure(case)))
                .collect();
            let again = cases.first().map(measure);
            let results: Vec<_> = handles
                .into_iter()
                .map(|h| h.join().expect("a measurement panicked"))
                .collect();
            (results, again)
        });
        let mut failures = Vec::new();
        if again.as_ref() != results.first() {
            failures.push(format!(
                "not deterministic: {again:?} then {:?}",
                results.first()
            ));
        }
        for (case, measured) in cases.iter().zip(results) {
            match (&case.expect, measured) {
                (
                    Expect::Limits {
                        turn_rate_radps,
                        turn_delay_s,
                        pitch_rate_radps,
                        pitch_delay_s,
                    },
                    Ok(limits),
                ) => {
                    println!("{}: {limits:?}", case.name);
                    let checks = [
                        ("turn rate", limits.max_turn_rate_radps, *turn_rate_radps),
                        ("turn delay", limits.turn_delay_s, *turn_delay_s),
                        (
                            "turn diameter (m)",
                            2.0 * limits.turn_radius_m(),
                            TURN_DIAMETER_M,
                        ),
                        ("pitch rate", limits.max_pitch_rate_radps, *pitch_rate_radps),
                        ("pitch delay", limits.pitch_delay_s, *pitch_delay_s),
                        (
                            "speed",
                            limits.speed_mps,
                            (case.plant.surge_speed_mps, case.plant.surge_speed_mps),
                        ),
                        (
                            "max pitch",
                            limits.max_pitch_rad,
                            (
                                case.max_pitch_deg.to_radians(),
                                case.max_pitch_deg.to_radians(),
                            ),
                        ),
                    ];
                    for (what, value, (lo, hi)) in checks {
                        if !(lo..=hi).contains(&value) {
                            failures
                                .push(format!("{}: {what} {value} not in [{lo}, {hi}]", case.name));
                        }
                    }
                }
                (Expect::Error(matches), Err(e)) if matches(&e) => {}
                (_, other) => failures.push(format!("{}: unexpected {other:?}", case.name)),
            }
        }
        assert!(failures.is_empty(), "failed:\n{}", failures.join("\n"));
    }

    fn deg(d: f64) -> f64 {
        d.to_radians()
    }

    /// The plant's documented full-rudder body yaw rate at 23 deg, rad/s (its turning-circle
    /// test).
    const PLANT_FULL_RUDDER_YAW_RATE_RADPS: f64 = 0.202;
    /// The range the fitted heading rate must fall in, rad/s: the documented yaw rate, up to
    /// 0.015 rad/s more (the heading rate of the free turn exceeds the body yaw rate by
    /// `1 / cos(theta)` with the turn's 13 deg of nose-up pitch, see the module docs).
    const TURN_RATE_RADPS: (f64, f64) = (
        PLANT_FULL_RUDDER_YAW_RATE_RADPS - 0.005,
        PLANT_FULL_RUDDER_YAW_RATE_RADPS + 0.015,
    );
    /// The plant's documented full-rudder turning diameter, m, with its test's tolerance.
    const TURN_DIAMETER_M: (f64, f64) = (27.5, 29.5);

    #[test]
    fn limits_measured_from_the_plant() {
        let fast_reference = MeasureConfig {
            pitch_reference_rate_limit_radps: deg(100.0),
            ..MeasureConfig::default()
        };
        // The plant at its coarsest RK4 substep (five times faster to fly; the numbers move
        // by well under the ranges), for every case but the documented default.
        let coarse = PlantConfig {
            rk4_substep_s: auv_plant::MAX_RK4_SUBSTEP_S,
            ..PlantConfig::default()
        };
        check(&[
            Case {
                // The first case is measured twice (deterministic).
                name: "coarse plant, 45 deg",
                plant: coarse.clone(),
                max_pitch_deg: 45.0,
                config: MeasureConfig::default(),
                expect: Expect::Limits {
                    turn_rate_radps: TURN_RATE_RADPS,
                    turn_delay_s: (0.5, 5.0),
                    pitch_rate_radps: (deg(5.0), deg(5.0)),
                    pitch_delay_s: (0.5, 4.0),
                },
            },
            Case {
                name: "default plant, 45 deg: the plant's turn, the autopilot's 5 deg/s",
                plant: PlantConfig::default(),
                max_pitch_deg: 45.0,
                config: MeasureConfig::default(),
                expect: Expect::Limits {
                    turn_rate_radps: TURN_RATE_RADPS,
                    turn_delay_s: (0.5, 5.0),
                    pitch_rate_radps: (deg(5.0), deg(5.0)),
                    pitch_delay_s: (0.5, 4.0),
                },
            },
            Case {
                // Without the reference limit the hull's own rate shows: ~9 deg/s.
                name: "coarse plant, 45 deg, no reference limit",
                plant: coarse.clone(),
                max_pitch_deg: 45.0,
                config: fast_reference,
                expect: Expect::Limits {
                    turn_rate_radps: TURN_RATE_RADPS,
                    turn_delay_s: (0.5, 5.0),
                    pitch_rate_radps: (deg(7.0), deg(10.0)),
                    pitch_delay_s: (0.5, 4.0),
                },
            },
            Case {
                // max pitch 0: the fit spans the 10 deg minimum; the rate is still building up
                // there, so the line is slower and the delay shorter than for 45 deg.
                name: "coarse plant, no pitch",
                plant: coarse.clone(),
                max_pitch_deg: 0.0,
                config: fast_reference,
                expect: Expect::Limits {
                    turn_rate_radps: TURN_RATE_RADPS,
                    turn_delay_s: (0.5, 5.0),
                    pitch_rate_radps: (deg(4.0), deg(10.0)),
                    pitch_delay_s: (0.5, 4.0),
                },
            },
            Case {
                // Slower fins: the same steady turn, reached later.
                name: "fins at 5 deg/s",
                plant: PlantConfig {
                    fin_rate_limit_dps: 5.0,
                    ..coarse.clone()
                },
                max_pitch_deg: 45.0,
                config: MeasureConfig::default(),
                expect: Expect::Limits {
                    turn_rate_radps: TURN_RATE_RADPS,
                    turn_delay_s: (3.5, 7.0),
                    pitch_rate_radps: (deg(5.0), deg(5.0)),
                    pitch_delay_s: (1.5, 6.0),
                },
            },
            Case {
                name: "max pitch NaN",
                plant: PlantConfig::default(),
                max_pitch_deg: f64::NAN,
                config: MeasureConfig::default(),
                expect: Expect::Error(|e| matches!(e, LimitsError::MaxPitch { .. })),
            },
            Case {
                name: "max pitch 90 deg",
                plant: PlantConfig::default(),
                max_pitch_deg: 90.0,
                config: MeasureConfig::default(),
                expect: Expect::Error(|e| matches!(e, LimitsError::MaxPitch { .. })),
            },
            Case {
                name: "max pitch negative",
                plant: PlantConfig::default(),
                max_pitch_deg: -5.0,
                config: MeasureConfig::default(),
                expect: Expect::Error(|e| matches!(e, LimitsError::MaxPitch { .. })),
            },
            Case {
                name: "invalid plant",
                plant: PlantConfig {
                    surge_speed_mps: -1.0,
                    ..PlantConfig::default()
                },
                max_pitch_deg: 45.0,
                config: MeasureConfig::default(),
                expect: Expect::Error(|e| matches!(e, LimitsError::Plant(_))),
            },
            Case {
                name: "turn too short to be steady",
                plant: coarse.clone(),
                max_pitch_deg: 45.0,
                config: MeasureConfig {
                    turn_duration_s: 8.0,
                    steady_window_s: 2.0,
                    ..MeasureConfig::default()
                },
                expect: Expect::Error(|e| matches!(e, LimitsError::TurnNotSteady { .. })),
            },
            Case {
                name: "pitch timeout too short",
                plant: coarse.clone(),
                max_pitch_deg: 45.0,
                config: MeasureConfig {
                    pitch_timeout_s: 2.0,
                    ..MeasureConfig::default()
                },
                expect: Expect::Error(|e| matches!(e, LimitsError::PitchNotReached { .. })),
            },
            Case {
                name: "zero step",
                plant: PlantConfig::default(),
                max_pitch_deg: 45.0,
                config: MeasureConfig {
                    step_s: 0.0,
                    ..MeasureConfig::default()
                },
                expect: Expect::Error(|e| {
                    matches!(
                        e,
                        LimitsError::Invalid {
                            field: "step_s",
                            ..
                        }
                    )
                }),
            },
        ]);
    }

    #[test]
    fn the_fitted_models_never_lead_the_vehicle() {
        // The conservative property of both fits, on the recorded histories themselves.
        let config = MeasureConfig::default();
        let plant = PlantConfig::default();
        let full = deg(plant.fin_limit_deg);
        // Over the fitted range: the whole turn, the pitch up to the top of the fit range.
        let model_lead = |history: &[(f64, f64)], fit: DelayRate, top: f64| {
            history
                .iter()
                .filter(|(_, angle)| *angle <= top)
                .map(|(t, angle)| fit.rate_radps * (t - fit.delay_s).max(0.0) - angle)
                .fold(f64::MIN, f64::max)
        };
        let turn = fly(
            &plant,
            FinDemand {
                rudder_rad: full,
                stern_rad: 0.0,
            },
            Axis::Heading,
            config.step_s,
            config.turn_duration_s,
            |_| false,
        )
        .unwrap();
        let turn_fit = fit_turn(&turn, &config).unwrap();
        let top = deg(45.0);
        let pitch = fly(
            &plant,
            FinDemand {
                rudder_rad: 0.0,
                stern_rad: -full,
            },
            Axis::Pitch,
            config.step_s,
            config.pitch_timeout_s,
            |p| p >= top,
        )
        .unwrap();
        let pitch_fit = fit_pitch(&pitch, top, config.pitch_timeout_s).unwrap();
        let leads = [
            ("turn", model_lead(&turn, turn_fit, f64::INFINITY)),
            ("pitch", model_lead(&pitch, pitch_fit, top)),
        ];
        println!("{turn_fit:?} {pitch_fit:?} {leads:?}");
        for (what, lead) in leads {
            assert!(
                lead <= 1e-12,
                "the {what} model leads the vehicle by {lead} rad"
            );
        }
    }
}
