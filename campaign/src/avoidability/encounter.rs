//! The encounter an assessment takes: the vehicle's start and direction, the obstacles
//! ([`Sphere`]s at constant velocity) and the radii, its validation, and why an input is refused
//! ([`EncounterError`]).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::geometry::{add, norm, scale, V3};
use crate::limits::LimitsError;

/// An obstacle: a sphere moving at constant velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sphere {
    /// Centre at t = 0, NED, m.
    pub position_m: [f64; 3],
    /// Constant velocity, NED, m/s.
    pub velocity_mps: [f64; 3],
    /// Radius, m; not negative.
    pub radius_m: f64,
}

impl Sphere {
    /// The centre at time `t_s`, m.
    pub fn centre_at(&self, t_s: f64) -> [f64; 3] {
        add(self.position_m, scale(self.velocity_mps, t_s))
    }
}

/// One obstacle encounter as the campaign generates it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Encounter {
    /// The vehicle's centre at t = 0, NED, m.
    pub start_m: [f64; 3],
    /// Direction of the vehicle's nominal motion (along the track) until the onset, NED; a
    /// unit vector (normalised here if it is not; refused if zero).
    pub direction: [f64; 3],
    /// The obstacles.
    pub obstacles: Vec<Sphere>,
    /// Avoidance onset, m: the centre-to-centre distance at which the planner starts to react
    /// (the planner's `avoidance_radius_m`, 150 m). Positive.
    pub onset_radius_m: f64,
    /// The vehicle's circle, m (the paper's 20 m): a clearance below it is a near miss. Not
    /// negative.
    pub vehicle_radius_m: f64,
}

/// Why [`assess`](super::assess) or [`first_seen`](super::first_seen) refused its input.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EncounterError {
    #[error("`{field}` is {value}, must be {expected}")]
    Invalid {
        field: String,
        value: f64,
        expected: &'static str,
    },
    #[error("`direction` {0:?} is not a finite non-zero vector")]
    Direction([f64; 3]),
    #[error("vehicle limits refused: {0}")]
    Limits(#[from] LimitsError),
}

pub(super) fn require(
    field: impl Into<String>,
    value: f64,
    ok: impl Fn(f64) -> bool,
    expected: &'static str,
) -> Result<(), EncounterError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(EncounterError::Invalid {
            field: field.into(),
            value,
            expected,
        })
    }
}

fn require_finite(field: &str, v: [f64; 3]) -> Result<(), EncounterError> {
    for (i, x) in v.iter().enumerate() {
        require(format!("{field}[{i}]"), *x, |_| true, "finite")?;
    }
    Ok(())
}

impl Encounter {
    /// `Ok` when every number is finite, the direction non-zero, the radii not negative and
    /// the onset radius positive.
    pub fn validate(&self) -> Result<(), EncounterError> {
        require_finite("start_m", self.start_m)?;
        let n = norm(self.direction);
        if !(n.is_finite() && n > 0.0) {
            return Err(EncounterError::Direction(self.direction));
        }
        require(
            "onset_radius_m",
            self.onset_radius_m,
            |v| v > 0.0,
            "positive",
        )?;
        require(
            "vehicle_radius_m",
            self.vehicle_radius_m,
            |v| v >= 0.0,
            "not negative",
        )?;
        for (i, o) in self.obstacles.iter().enumerate() {
            require_finite(&format!("obstacles[{i}].position_m"), o.position_m)?;
            require_finite(&format!("obstacles[{i}].velocity_mps"), o.velocity_mps)?;
            require(
                format!("obstacles[{i}].radius_m"),
                o.radius_m,
                |v| v >= 0.0,
                "not negative",
            )?;
        }
        Ok(())
    }

    /// The unit direction (validated non-zero).
    pub(super) fn unit_direction(&self) -> V3 {
        scale(self.direction, 1.0 / norm(self.direction))
    }
}
