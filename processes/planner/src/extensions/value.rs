//! The value check the layers' configurations share.

use crate::error::PlannerConfigError;

/// A value check shared by the layers: finite and at least `min` (exclusive when `strict`).
pub(crate) fn check(
    key: &str,
    value: f64,
    min: f64,
    strict: bool,
    requirement: &'static str,
) -> Result<(), PlannerConfigError> {
    let ok = value.is_finite() && if strict { value > min } else { value >= min };
    if ok {
        Ok(())
    } else {
        Err(PlannerConfigError::InvalidSetting {
            key: format!("extensions.{key}"),
            value,
            requirement,
        })
    }
}
