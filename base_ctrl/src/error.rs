//! Errors of the base controller; each names the offending field.

use thiserror::Error;

/// Invalid base-controller parameter (configuration time only).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BaseError {
    /// Invalid gain (from `control_types`' validation).
    #[error(transparent)]
    Gain(#[from] control_types::ParamError),
    /// A period that is zero, negative or not finite.
    #[error("`{field}` must be a positive finite period in seconds, got {value}")]
    InvalidPeriod { field: &'static str, value: f64 },
    /// `T_b` is not an integer multiple `n ≥ 1` of `T_m` (relative tolerance 1e-9).
    #[error("`t_b` = {t_b} s must be an integer multiple (>= 1) of `t_m` = {t_m} s")]
    NotIntegerMultiple { t_m: f64, t_b: f64 },
    /// Hold ratio `n = T_b / T_m` must be at least 1.
    #[error("`{field}` must be >= 1, got {value}")]
    InvalidRatio { field: &'static str, value: u32 },
}
