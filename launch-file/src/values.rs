//! The checks of one launch-file value, each refusing with the value's key and what is wrong
//! with it.

/// `value` of `key` is a finite number (`auv_vocabulary::check::finite`, worded for a launch
/// file's error, which names the key and line itself).
pub(crate) fn finite(key: &str, value: f64) -> Result<(), (String, String)> {
    auv_vocabulary::check::finite(key, value).map_err(|e| {
        (
            e.field().to_string(),
            format!("must be a finite number, not {value}"),
        )
    })
}

pub(crate) fn non_negative_at_most(
    key: &str,
    value: f64,
    max: f64,
) -> Result<(), (String, String)> {
    finite(key, value)?;
    if !(0.0..=max).contains(&value) {
        return Err((
            key.to_string(),
            format!("must be in [0, {max}], not {value}"),
        ));
    }
    Ok(())
}

pub(crate) fn positive_at_most(key: &str, value: f64, max: f64) -> Result<(), (String, String)> {
    finite(key, value)?;
    if value <= 0.0 || value > max {
        return Err((
            key.to_string(),
            format!("must be in (0, {max}], not {value}"),
        ));
    }
    Ok(())
}
