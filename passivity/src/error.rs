//! Errors of the passivity crate; each names the offending field or input.

use thiserror::Error;

/// Invalid configuration (construction time) or rejected input (per tick).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PassivityError {
    /// A configuration field that is refused: the field (`e0[4]`, `v_min_angular`) and what is
    /// wrong with it, as separate data so a caller can prefix its table.
    #[error("`{field}` {problem}")]
    Config {
        field: String,
        problem: ConfigProblem,
    },
    /// A NaN or infinite input to `step`/`update`. The observer state is left unchanged.
    #[error("non-finite input `{input}[{dof}]` = {value}; passivity state left unchanged")]
    NonFiniteInput {
        input: &'static str,
        dof: usize,
        value: f64,
    },
    /// The damping limit is configured (`beta_limit`) but the sample carries no base mobility
    /// to derive it from (`PortSample::mobility`), or the mass matrix at this state is not
    /// positive definite. State left unchanged.
    #[error(
        "`beta_limit` needs the base's mobility (H⁻¹)_bb, {reason}; passivity state left unchanged"
    )]
    NoMobility { reason: &'static str },
    /// Finite inputs so large that the observed energy would overflow. State left unchanged.
    #[error("observed energy of dof {dof} would become {value}; passivity state left unchanged")]
    EnergyOverflow { dof: usize, value: f64 },
}

/// What is wrong with a configuration field ([`PassivityError::Config`]).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigProblem {
    /// NaN or infinite where a finite value is required.
    #[error("must be finite, got {value}")]
    NonFinite { value: f64 },
    /// Negative where `>= 0` is required.
    #[error("must be non-negative, got {value}")]
    Negative { value: f64 },
    /// Zero, negative or NaN where `> 0` is required.
    #[error("must be positive, got {value}")]
    NonPositive { value: f64 },
    /// A value that contradicts another field of the configuration.
    #[error("{message}")]
    Conflict { message: String },
}

impl PassivityError {
    pub(crate) fn config(field: impl Into<String>, problem: ConfigProblem) -> Self {
        Self::Config {
            field: field.into(),
            problem,
        }
    }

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
        return Err(PassivityError::config(
            field,
            ConfigProblem::NonFinite { value },
        ));
    }
    if value <= 0.0 {
        return Err(PassivityError::config(
            field,
            ConfigProblem::NonPositive { value },
        ));
    }
    Ok(())
}

pub(crate) fn require_non_negative_finite(field: &str, value: f64) -> Result<(), PassivityError> {
    if !value.is_finite() {
        return Err(PassivityError::config(
            field,
            ConfigProblem::NonFinite { value },
        ));
    }
    if value < 0.0 {
        return Err(PassivityError::config(
            field,
            ConfigProblem::Negative { value },
        ));
    }
    Ok(())
}

/// `>= 0`, `+inf` allowed (no cap), NaN rejected.
pub(crate) fn require_cap(field: &str, value: f64) -> Result<(), PassivityError> {
    if value.is_nan() || value < 0.0 {
        return Err(PassivityError::config(
            field,
            ConfigProblem::Negative { value },
        ));
    }
    Ok(())
}
