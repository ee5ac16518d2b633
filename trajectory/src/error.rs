//! Why a trajectory was refused.

/// A refused trajectory parameter: its key relative to the trajectory's table
/// (`duration_s`, `waypoints[2].quaternion_wxyz`) and why. The scenario prefixes the table.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{key}`: {reason}")]
pub struct TrajectoryError {
    pub key: String,
    pub reason: String,
}

impl TrajectoryError {
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            reason: reason.into(),
        }
    }
}

/// `value` must be finite and `>= 0` (`positive`: `> 0`).
pub(crate) fn require_time(key: &str, value: f64, positive: bool) -> Result<(), TrajectoryError> {
    let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
    if ok {
        Ok(())
    } else {
        let what = if positive { "positive" } else { "at least 0" };
        Err(TrajectoryError::new(
            key,
            format!("must be finite and {what} (s), got {value}"),
        ))
    }
}

/// Every component finite.
pub(crate) fn require_finite(key: &str, v: &[f64]) -> Result<(), TrajectoryError> {
    match v.iter().find(|x| !x.is_finite()) {
        None => Ok(()),
        Some(x) => Err(TrajectoryError::new(
            key,
            format!("must be finite, got {x}"),
        )),
    }
}
