//! Parameter errors name the offending field (e.g. `kd[4]`) so a bad scenario file can be fixed
//! without reading code.

use thiserror::Error;

/// An invalid controller parameter, raised at configuration time (never in the control loop).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// NaN or infinite entry.
    #[error("`{field}` must be finite, got {value}")]
    NonFinite { field: String, value: f64 },
    /// Negative diagonal gain (a negative stiffness or damping injects energy).
    #[error("`{field}` must be non-negative, got {value}")]
    Negative { field: String, value: f64 },
    /// Full gain matrix not symmetric; `value` is the largest asymmetry |m_ij − m_ji|.
    #[error("`{field}` must be symmetric, largest |m_ij - m_ji| is {value}")]
    NotSymmetric { field: String, value: f64 },
    /// Full gain matrix with a negative eigenvalue; `value` is the smallest eigenvalue.
    #[error("`{field}` must be positive semi-definite, smallest eigenvalue is {value}")]
    NotPositiveSemiDefinite { field: String, value: f64 },
    /// A choice between keys made wrongly (both given, neither, or a bad value).
    #[error("`{field}` {what}")]
    Choice { field: String, what: String },
}
