//! The autopilot's tunables ([`AutopilotConfig`], one [`LoopConfig`] per fin) and their
//! validation ([`AutopilotConfigError`]).

use auv_vocabulary::check::{finite, positive, ValueError};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The largest fin deflection any configuration may command, deg: a fact of the vehicle.
pub use auv_vocabulary::FIN_HARDWARE_LIMIT_DEG;

/// One PID loop: gains and the limits of the fin it drives.
///
/// Units: the fin angle is in rad, the error in rad, so `kp` is rad of fin per rad of error,
/// `kd_s` rad of fin per rad/s of rate (s), `ki_per_s` rad of fin per rad s of integrated
/// error (1/s). Signs: with `error = command - measured`, the NPS AUV II needs negative gains
/// (a positive rudder turns to port, a positive stern plane pitches the nose down), so
/// [`AutopilotConfig::validate`] requires `kp < 0`, `kd_s <= 0`, `ki_per_s <= 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopConfig {
    /// Proportional gain, rad/rad.
    pub kp: f64,
    /// Derivative gain, s (acts on the measured rate, see `auv-autopilot`'s docs).
    pub kd_s: f64,
    /// Integral gain, 1/s.
    pub ki_per_s: f64,
    /// Output saturation, deg (symmetric).
    pub output_limit_deg: f64,
    /// Output slew-rate limit, deg/s (symmetric).
    pub rate_limit_dps: f64,
}

use auv_vocabulary::paper::{
    FIN_LIMIT_DEG as PAPER_FIN_LIMIT_DEG, FIN_RATE_LIMIT_DPS as PAPER_FIN_RATE_LIMIT_DPS,
};
/// Paper section 5, rudder (heading) loop: K_pDR, K_dDR, K_iDR.
const PAPER_RUDDER_KP: f64 = -1.3;
const PAPER_RUDDER_KD_S: f64 = -2.7;
const PAPER_RUDDER_KI_PER_S: f64 = -0.0001;
/// Paper section 5, stern-plane (pitch) loop: K_pDS, K_dDS, K_iDS.
const PAPER_STERN_KP: f64 = -7.0;
const PAPER_STERN_KD_S: f64 = -4.3;
const PAPER_STERN_KI_PER_S: f64 = -0.013;

impl LoopConfig {
    /// The paper's rudder loop on heading error: Kp -1.3, Kd -2.7 s, Ki -0.0001 1/s, +-23 deg,
    /// +-10 deg/s.
    pub const PAPER_RUDDER: LoopConfig = LoopConfig {
        kp: PAPER_RUDDER_KP,
        kd_s: PAPER_RUDDER_KD_S,
        ki_per_s: PAPER_RUDDER_KI_PER_S,
        output_limit_deg: PAPER_FIN_LIMIT_DEG,
        rate_limit_dps: PAPER_FIN_RATE_LIMIT_DPS,
    };

    /// The paper's stern-plane loop on pitch error: Kp -7, Kd -4.3 s, Ki -0.013 1/s, +-23 deg,
    /// +-10 deg/s.
    pub const PAPER_STERN: LoopConfig = LoopConfig {
        kp: PAPER_STERN_KP,
        kd_s: PAPER_STERN_KD_S,
        ki_per_s: PAPER_STERN_KI_PER_S,
        output_limit_deg: PAPER_FIN_LIMIT_DEG,
        rate_limit_dps: PAPER_FIN_RATE_LIMIT_DPS,
    };
}

/// Shaping of one command before its loop (`auv-autopilot`'s `ReferenceFilter`): a critically
/// damped second-order reference model of natural frequency `natural_frequency_radps` whose
/// rate is clamped at `rate_limit_dps`. Disabled, the loop acts on the raw command.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandFilter {
    /// Whether the command is shaped at all.
    pub enabled: bool,
    /// Natural frequency of the reference model, rad/s.
    pub natural_frequency_radps: f64,
    /// Largest rate of the reference, deg/s.
    pub rate_limit_dps: f64,
}

/// Natural frequency of the default pitch-command filter, rad/s: half the stern loop's own
/// closed-loop frequency (~2 rad/s linearised at 3 m/s), slow enough that the fin never has to
/// slew faster than its 10 deg/s while tracking.
const DEFAULT_PITCH_FILTER_WN_RADPS: f64 = 1.0;
/// Rate limit of the default pitch-command filter, deg/s.
const DEFAULT_PITCH_FILTER_RATE_DPS: f64 = 5.0;

impl CommandFilter {
    /// The default pitch-command filter: 1 rad/s, 5 deg/s. Measured on the NPS AUV II plant
    /// (`auv-autopilot`'s closed-loop tests): pitch steps from 1 to 60 deg settle without
    /// overshoot, where the raw command overshoots by 37 % (20 deg step) because the paper's
    /// stern gains ask for more than the 10 deg/s fin rate.
    pub const PITCH_DEFAULT: CommandFilter = CommandFilter {
        enabled: true,
        natural_frequency_radps: DEFAULT_PITCH_FILTER_WN_RADPS,
        rate_limit_dps: DEFAULT_PITCH_FILTER_RATE_DPS,
    };

    /// The default heading-command filter: disabled (the paper's rudder loop settles heading
    /// steps without overshoot on its own); the numbers are those used when it is enabled.
    pub const HEADING_DEFAULT: CommandFilter = CommandFilter {
        enabled: false,
        natural_frequency_radps: DEFAULT_PITCH_FILTER_WN_RADPS,
        rate_limit_dps: DEFAULT_PITCH_FILTER_RATE_DPS,
    };

    fn validate(&self, name: &str) -> Result<(), AutopilotConfigError> {
        for (field, value) in [
            ("natural_frequency_radps", self.natural_frequency_radps),
            ("rate_limit_dps", self.rate_limit_dps),
        ] {
            positive(&format!("{name}.{field}"), value)?;
        }
        Ok(())
    }
}

/// Both loops and their command filters. `Default` is the paper's loops (section 5) and the
/// pitch-command filter [`CommandFilter::PITCH_DEFAULT`]. In a config file every table is
/// optional (a missing one takes its default), but a table given must be complete.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AutopilotConfig {
    /// Rudder loop on heading error.
    pub rudder: LoopConfig,
    /// Stern-plane loop on pitch error.
    pub stern: LoopConfig,
    /// Shaping of the heading command.
    pub heading_filter: CommandFilter,
    /// Shaping of the pitch command.
    pub pitch_filter: CommandFilter,
}

impl Default for AutopilotConfig {
    fn default() -> Self {
        AutopilotConfig {
            rudder: LoopConfig::PAPER_RUDDER,
            stern: LoopConfig::PAPER_STERN,
            heading_filter: CommandFilter::HEADING_DEFAULT,
            pitch_filter: CommandFilter::PITCH_DEFAULT,
        }
    }
}

/// Why an [`AutopilotConfig`] was refused. `field` is the full path, e.g. `rudder.kp`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AutopilotConfigError {
    #[error("autopilot config {0}")]
    Value(#[from] ValueError),
    #[error(
        "autopilot config `{field}` is {value}, must be {required}: with error = command - \
         measured the NPS AUV II needs negative gains (positive rudder turns to port, positive \
         stern plane pitches nose down)"
    )]
    WrongSign {
        field: String,
        value: f64,
        required: &'static str,
    },
    #[error(
        "autopilot config `{field}` is {value} deg, beyond the {max_deg} deg the fins can deflect"
    )]
    LimitBeyondHardware {
        field: String,
        value: f64,
        max_deg: f64,
    },
}

impl LoopConfig {
    fn validate(&self, name: &str) -> Result<(), AutopilotConfigError> {
        let path = |field: &str| format!("{name}.{field}");
        for (field, value) in [
            ("kp", self.kp),
            ("kd_s", self.kd_s),
            ("ki_per_s", self.ki_per_s),
            ("output_limit_deg", self.output_limit_deg),
            ("rate_limit_dps", self.rate_limit_dps),
        ] {
            finite(&path(field), value)?;
        }
        for (field, value) in [
            ("output_limit_deg", self.output_limit_deg),
            ("rate_limit_dps", self.rate_limit_dps),
        ] {
            positive(&path(field), value)?;
        }
        if self.kp >= 0.0 {
            return Err(AutopilotConfigError::WrongSign {
                field: path("kp"),
                value: self.kp,
                required: "negative",
            });
        }
        for (field, value) in [("kd_s", self.kd_s), ("ki_per_s", self.ki_per_s)] {
            if value > 0.0 {
                return Err(AutopilotConfigError::WrongSign {
                    field: path(field),
                    value,
                    required: "zero or negative",
                });
            }
        }
        if self.output_limit_deg > FIN_HARDWARE_LIMIT_DEG {
            return Err(AutopilotConfigError::LimitBeyondHardware {
                field: path("output_limit_deg"),
                value: self.output_limit_deg,
                max_deg: FIN_HARDWARE_LIMIT_DEG,
            });
        }
        Ok(())
    }
}

impl AutopilotConfig {
    /// `Ok` when every number is finite, the limits and filter parameters are positive, the
    /// fin limits within [`FIN_HARDWARE_LIMIT_DEG`], and the gains have the signs the fin
    /// convention needs.
    pub fn validate(&self) -> Result<(), AutopilotConfigError> {
        self.rudder.validate("rudder")?;
        self.stern.validate("stern")?;
        self.heading_filter.validate("heading_filter")?;
        self.pitch_filter.validate("pitch_filter")
    }
}
