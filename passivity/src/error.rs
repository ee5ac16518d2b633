//! Errors of the passivity crate; each names the offending field or input.

use thiserror::Error;

/// Invalid configuration (construction time) or rejected input (per tick).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PassivityError {
    /// NaN or infinite where a finite value is required.
    #[error("`{field}` must be finite, got {value}")]
    NonFinite { field: String, value: f64 },
    /// Negative where `>= 0` is required.
    #[error("`{field}` must be non-negative, got {value}")]
    Negative { field: String, value: f64 },
    /// Zero, negative or NaN where `> 0` is required.
    #[error("`{field}` must be positive, got {value}")]
    NonPositive { field: String, value: f64 },
    /// A value that contradicts another field of the configuration.
    #[error("`{field}` {message}")]
    Conflict { field: String, message: String },
    /// A NaN or infinite input to `step`/`update`. The observer state is left unchanged.
    #[error("non-finite input `{input}[{dof}]` = {value}; passivity state left unchanged")]
    NonFiniteInput {
        input: &'static str,
        dof: usize,
        value: f64,
    },
    /// Finite inputs so large that the observed energy would overflow. State left unchanged.
    #[error("observed energy of dof {dof} would become {value}; passivity state left unchanged")]
    EnergyOverflow { dof: usize, value: f64 },
}

impl PassivityError {
    /// Re-labels a per-dof input error with the dof index used by the 6-dof wrapper.
    pub(crate) fn at_dof(self, dof: usize) -> Self {
        match self {
            Self::NonFiniteInput { input, value, .. } => Self::NonFiniteInput { input, dof, value },
            Self::EnergyOverflow { value, .. } => Self::EnergyOverflow { dof, value },
            other => other,
        }
    }
}

pub(crate) fn require_positive(field: &str, value: f64) -> Result<(), PassivityError> {
    if !value.is_finite() {
        return Err(PassivityError::NonFinite {
            field: field.to_owned(),
            value,
        });
    }
    if value <= 0.0 {
        return Err(PassivityError::NonPositive {
            field: field.to_owned(),
            value,
        });
    }
    Ok(())
}

pub(crate) fn require_non_negative_finite(field: &str, value: f64) -> Result<(), PassivityError> {
    if !value.is_finite() {
        return Err(PassivityError::NonFinite {
            field: field.to_owned(),
            value,
        });
    }
    if value < 0.0 {
        return Err(PassivityError::Negative {
            field: field.to_owned(),
            value,
        });
    }
    Ok(())
}

/// `>= 0`, `+inf` allowed (no cap), NaN rejected.
pub(crate) fn require_cap(field: &str, value: f64) -> Result<(), PassivityError> {
    if value.is_nan() || value < 0.0 {
        return Err(PassivityError::Negative {
            field: field.to_owned(),
            value,
        });
    }
    Ok(())
}
