//! The value check the layers' configurations share.

use crate::planner::PlannerConfigError;
use auv_vocabulary::check::finite;

/// A value check shared by the layers: finite (the shared [`finite`]) and at least `min`
/// (exclusive when `strict`); refused as the planner says it, with `requirement`.
pub(crate) fn check(
    key: &str,
    value: f64,
    min: f64,
    strict: bool,
    requirement: &'static str,
) -> Result<(), PlannerConfigError> {
    let key = format!("extensions.{key}");
    let ok = finite(&key, value).is_ok() && if strict { value > min } else { value >= min };
    if ok {
        Ok(())
    } else {
        Err(PlannerConfigError::InvalidSetting {
            key,
            value,
            requirement,
        })
    }
}
