//! The plant's tunables ([`PlantConfig`]), the start condition ([`InitialCondition`]) and their
//! validation ([`PlantConfigError`]).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::coefficients::{
    MODEL_PROPELLER_LIMIT_RPM, MSS_ACTUATOR_TIME_CONSTANT_S, PROP_ADVANCE_M_PER_RAD,
};

/// The largest fin deflection any configuration may ask for, deg.
pub use auv_vocabulary::FIN_HARDWARE_LIMIT_DEG;

/// The radius of the vehicle's tightest turn, m: full rudder at [`FIN_HARDWARE_LIMIT_DEG`] at
/// the paper's 3 m/s: 11.48 m measured by the model's turning-circle test, rounded down (the
/// paper's 23 deg give 14.25 m). No fin limit a launch file may set turns tighter, so two waypoints
/// closer than this cannot be flown as a track.
pub const MIN_TURNING_RADIUS_M: f64 = 11.0;

/// The largest RK4 substep accepted, s. The hull's fastest mode (pitch-rate damping,
/// `-Muq (rho/2) L^4 u / (Iy - Mqdot (rho/2) L^5)` about 1.6 1/s at 3 m/s) needs h well below
/// 1/1.6 s for RK4 to be accurate; 0.05 s keeps the local error below 1e-6 of the state.
pub const MAX_RK4_SUBSTEP_S: f64 = 0.05;

/// RK4 takes at least this many substeps per actuator time constant (accuracy of the
/// first-order fin and shaft lags).
pub const MIN_SUBSTEPS_PER_TIME_CONSTANT: f64 = 2.0;

/// Seconds per minute, for rpm <-> rad/s.
const SECONDS_PER_MINUTE: f64 = 60.0;

/// Converts a shaft speed in rpm to rad/s.
pub fn rpm_to_radps(rpm: f64) -> f64 {
    rpm * std::f64::consts::TAU / SECONDS_PER_MINUTE
}

/// Converts a shaft speed in rad/s to rpm.
pub fn radps_to_rpm(radps: f64) -> f64 {
    radps * SECONDS_PER_MINUTE / std::f64::consts::TAU
}

/// The shaft speed at which thrust balances the hull's axial drag at `speed_mps` in straight
/// running (propeller ratio 1, see [`PROP_ADVANCE_M_PER_RAD`]), rpm. 2387 rpm at 3 m/s.
pub fn self_propulsion_rpm(speed_mps: f64) -> f64 {
    radps_to_rpm(speed_mps / PROP_ADVANCE_M_PER_RAD)
}

/// Every tunable of the plant, with its unit in its name.
///
/// `Default` is the paper's vehicle: fins limited to +-23 deg and +-10 deg/s, surge held at
/// 3 m/s, RK4 at 0.01 s.
///
/// # Propeller limit
///
/// The model's own limit (1500 rpm, [`MODEL_PROPELLER_LIMIT_RPM`]) allows only 1.88 m/s:
/// with the model's propeller law, steady speed is `0.012 n` (n in rad/s), so 3 m/s needs
/// 2387 rpm ([`self_propulsion_rpm`]). The default limit is 4000 rpm: a full-rudder (23 deg)
/// turn at 3 m/s needs 3804 rpm (the extra drag of the rudder, `Xdrdr`, and of the sway/yaw
/// terms; measured by the turning-circle test), so 4000 rpm holds the paper's constant 3 m/s
/// in every manoeuvre with a little margin to accelerate; the top straight speed becomes
/// 5.0 m/s. [`PlantConfig::validate`] refuses a limit below the self-propulsion rpm of the
/// configured surge speed.
///
/// # Speed loop
///
/// The propeller command is `n_cmd = n_sp(u_ref) + kp (u_ref - u) + ki * integral(u_ref - u)`,
/// `n_sp` the self-propulsion rpm (feed-forward), saturated at `+-propeller_max_rpm`, with
/// conditional integration (the integral stops while the command is saturated in the direction
/// of the error). The shaft follows `n_cmd` with a first-order lag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// Fixed RK4 integration substep, s. `Plant::step(dt)` divides `dt` into
    /// `ceil(dt / rk4_substep_s)` equal substeps.
    pub rk4_substep_s: f64,
    /// Longest `dt` one `Plant::step` accepts, s (guards against a runaway substep count).
    pub max_step_s: f64,
    /// Fin deflection limit, both fins, deg (paper: 23). At most [`FIN_HARDWARE_LIMIT_DEG`].
    pub fin_limit_deg: f64,
    /// Fin slew-rate limit, both fins, deg/s (paper: 10).
    pub fin_rate_limit_dps: f64,
    /// First-order time constant of the fin servos, s (\[MSS] 2024: 0.1). The fin moves as
    /// `d(delta)/dt = clamp((delta_cmd - delta) / T, +-rate limit)`.
    pub fin_time_constant_s: f64,
    /// Surge speed the propeller speed loop holds, m/s (paper: 3).
    pub surge_speed_mps: f64,
    /// Propeller shaft speed limit, rpm (both directions). See the type docs.
    pub propeller_max_rpm: f64,
    /// First-order time constant of the propeller shaft, s (\[MSS] 2024: 0.1).
    pub propeller_time_constant_s: f64,
    /// Proportional gain of the speed loop, rpm per m/s of surge error.
    pub speed_loop_kp_rpm_per_mps: f64,
    /// Integral gain of the speed loop, rpm per m of integrated surge error.
    pub speed_loop_ki_rpm_per_m: f64,
}

use auv_vocabulary::paper::{
    FIN_LIMIT_DEG as PAPER_FIN_LIMIT_DEG, FIN_RATE_LIMIT_DPS as PAPER_FIN_RATE_LIMIT_DPS,
    SURGE_SPEED_MPS as PAPER_SURGE_SPEED_MPS,
};
/// Default RK4 substep, s.
const DEFAULT_RK4_SUBSTEP_S: f64 = 0.01;
/// Default longest step, s.
const DEFAULT_MAX_STEP_S: f64 = 1.0;
/// Default propeller limit, rpm (see [`PlantConfig`]).
const DEFAULT_PROPELLER_MAX_RPM: f64 = 4000.0;
/// Default speed-loop proportional gain, rpm/(m/s). With the thrust slope at 3 m/s (0.41 N/rpm)
/// it adds 2040 N/(m/s) of damping to the hull's own 324 N/(m/s) (surge mass 6020 kg).
const DEFAULT_SPEED_KP_RPM_PER_MPS: f64 = 5000.0;
/// Default speed-loop integral gain, rpm/m: with the proportional gain, a speed loop of natural
/// frequency ~0.23 rad/s and damping ratio ~0.85 (linearised at 3 m/s).
const DEFAULT_SPEED_KI_RPM_PER_M: f64 = 800.0;

impl Default for PlantConfig {
    fn default() -> Self {
        PlantConfig {
            rk4_substep_s: DEFAULT_RK4_SUBSTEP_S,
            max_step_s: DEFAULT_MAX_STEP_S,
            fin_limit_deg: PAPER_FIN_LIMIT_DEG,
            fin_rate_limit_dps: PAPER_FIN_RATE_LIMIT_DPS,
            fin_time_constant_s: MSS_ACTUATOR_TIME_CONSTANT_S,
            surge_speed_mps: PAPER_SURGE_SPEED_MPS,
            propeller_max_rpm: DEFAULT_PROPELLER_MAX_RPM,
            propeller_time_constant_s: MSS_ACTUATOR_TIME_CONSTANT_S,
            speed_loop_kp_rpm_per_mps: DEFAULT_SPEED_KP_RPM_PER_MPS,
            speed_loop_ki_rpm_per_m: DEFAULT_SPEED_KI_RPM_PER_M,
        }
    }
}

/// Why a [`PlantConfig`] or an [`InitialCondition`] was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlantConfigError {
    /// A state to resume from holds a non-finite number.
    #[error("the state to resume from is not finite")]
    ResumeNotFinite,
    #[error("plant config {0}")]
    Value(#[from] auv_vocabulary::check::ValueError),
    #[error(
        "plant config `fin_limit_deg` is {value_deg} deg, beyond the {max_deg} deg the fins can \
         deflect"
    )]
    FinLimitBeyondHardware { value_deg: f64, max_deg: f64 },
    #[error("plant config `rk4_substep_s` is {value_s} s, above the {max_s} s allowed ({reason})")]
    SubstepTooLarge {
        value_s: f64,
        max_s: f64,
        reason: &'static str,
    },
    #[error(
        "plant config `propeller_max_rpm` is {limit_rpm} rpm, below the {needed_rpm:.0} rpm needed \
         to hold `surge_speed_mps` (the model's own limit of {model_rpm} rpm is too low for 3 m/s)",
        model_rpm = MODEL_PROPELLER_LIMIT_RPM
    )]
    PropellerLimitTooLow { limit_rpm: f64, needed_rpm: f64 },
    /// The model's mass matrix could not be inverted: cannot happen with the published
    /// coefficients (it is positive definite); reported rather than panicking.
    #[error("the model's mass matrix is singular")]
    SingularMassMatrix,
    #[error("initial condition `{field}` is {value}, not a finite number")]
    InitialNotFinite { field: &'static str, value: f64 },
    #[error("initial condition `speed_mps` is {value} m/s, must not be negative")]
    InitialSpeedNegative { value: f64 },
    #[error(
        "initial condition `pitch_rad` is {value} rad, must be inside (-pi/2, pi/2) (zyx Euler \
         angles are singular at +-90 deg)"
    )]
    InitialPitchOutOfRange { value: f64 },
}

fn finite_positive(field: &'static str, value: f64) -> Result<(), PlantConfigError> {
    Ok(auv_vocabulary::check::positive(field, value)?)
}

impl PlantConfig {
    /// `Ok` when every field is finite and positive, the fin limit is within the hardware
    /// ([`FIN_HARDWARE_LIMIT_DEG`]), the substep is small enough
    /// ([`MAX_RK4_SUBSTEP_S`], [`MIN_SUBSTEPS_PER_TIME_CONSTANT`], `max_step_s`) and the
    /// propeller limit can reach the surge speed.
    pub fn validate(&self) -> Result<(), PlantConfigError> {
        let fields = [
            ("rk4_substep_s", self.rk4_substep_s),
            ("max_step_s", self.max_step_s),
            ("fin_limit_deg", self.fin_limit_deg),
            ("fin_rate_limit_dps", self.fin_rate_limit_dps),
            ("fin_time_constant_s", self.fin_time_constant_s),
            ("surge_speed_mps", self.surge_speed_mps),
            ("propeller_max_rpm", self.propeller_max_rpm),
            ("propeller_time_constant_s", self.propeller_time_constant_s),
            ("speed_loop_kp_rpm_per_mps", self.speed_loop_kp_rpm_per_mps),
            ("speed_loop_ki_rpm_per_m", self.speed_loop_ki_rpm_per_m),
        ];
        for (field, value) in fields {
            finite_positive(field, value)?;
        }
        if self.fin_limit_deg > FIN_HARDWARE_LIMIT_DEG {
            return Err(PlantConfigError::FinLimitBeyondHardware {
                value_deg: self.fin_limit_deg,
                max_deg: FIN_HARDWARE_LIMIT_DEG,
            });
        }
        let time_constant_bound = self.fin_time_constant_s.min(self.propeller_time_constant_s)
            / MIN_SUBSTEPS_PER_TIME_CONSTANT;
        let bounds = [
            (MAX_RK4_SUBSTEP_S, "the hull dynamics' accuracy bound"),
            (
                time_constant_bound,
                "half the smallest actuator time constant",
            ),
            (self.max_step_s, "`max_step_s`"),
        ];
        for (max_s, reason) in bounds {
            if self.rk4_substep_s > max_s {
                return Err(PlantConfigError::SubstepTooLarge {
                    value_s: self.rk4_substep_s,
                    max_s,
                    reason,
                });
            }
        }
        let needed_rpm = self_propulsion_rpm(self.surge_speed_mps);
        if self.propeller_max_rpm < needed_rpm {
            return Err(PlantConfigError::PropellerLimitTooLow {
                limit_rpm: self.propeller_max_rpm,
                needed_rpm,
            });
        }
        Ok(())
    }
}

/// Where and how the vehicle starts: at `position_m` (NED), with the given yaw and pitch, zero
/// roll, moving straight ahead at `speed_mps` (surge only, zero rates), fins at zero and the
/// propeller at the self-propulsion speed of `speed_mps`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialCondition {
    /// Start position, NED, m.
    pub position_m: [f64; 3],
    /// Start yaw (heading), rad, from north toward east.
    pub yaw_rad: f64,
    /// Start pitch, rad, positive nose up; inside (-pi/2, pi/2).
    pub pitch_rad: f64,
    /// Start surge speed, m/s (normally `PlantConfig::surge_speed_mps`); not negative.
    pub speed_mps: f64,
}

impl InitialCondition {
    /// `Ok` when every number is finite, the speed not negative and the pitch inside
    /// (-pi/2, pi/2).
    pub fn validate(&self) -> Result<(), PlantConfigError> {
        let fields = [
            ("position_m[0]", self.position_m[0]),
            ("position_m[1]", self.position_m[1]),
            ("position_m[2]", self.position_m[2]),
            ("yaw_rad", self.yaw_rad),
            ("pitch_rad", self.pitch_rad),
            ("speed_mps", self.speed_mps),
        ];
        for (field, value) in fields {
            if !value.is_finite() {
                return Err(PlantConfigError::InitialNotFinite { field, value });
            }
        }
        if self.speed_mps < 0.0 {
            return Err(PlantConfigError::InitialSpeedNegative {
                value: self.speed_mps,
            });
        }
        if self.pitch_rad.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(PlantConfigError::InitialPitchOutOfRange {
                value: self.pitch_rad,
            });
        }
        Ok(())
    }
}
