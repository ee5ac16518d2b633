//! Parameter errors name the offending field (e.g. `kd[4]`) so a bad scenario file can be fixed
//! without reading code. The field and the problem are separate data, so that a caller which
//! knows the table (`[arm]`) can name the full key without reading it back out of the message.

use thiserror::Error;

/// An invalid controller parameter, raised at configuration time (never in the control loop).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("`{field}` {problem}")]
pub struct ParamError {
    /// The field within its table: `kd[4]`, `kp[(0, 1)]`, `damping_ratio`.
    pub field: String,
    pub problem: ParamProblem,
}

/// What is wrong with a [`ParamError`]'s field.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamProblem {
    /// NaN or infinite entry.
    #[error("must be finite, got {value}")]
    NonFinite { value: f64 },
    /// Negative diagonal gain (a negative stiffness or damping injects energy).
    #[error("must be non-negative, got {value}")]
    Negative { value: f64 },
    /// Full gain matrix not symmetric; `value` is the largest asymmetry |m_ij − m_ji|.
    #[error("must be symmetric, largest |m_ij - m_ji| is {value}")]
    NotSymmetric { value: f64 },
    /// Full gain matrix with a negative eigenvalue; `value` is the smallest eigenvalue.
    #[error("must be positive semi-definite, smallest eigenvalue is {value}")]
    NotPositiveSemiDefinite { value: f64 },
    /// A choice between keys made wrongly (both given, neither, or a bad value).
    #[error("{what}")]
    Choice { what: String },
}

impl ParamError {
    pub fn new(field: impl Into<String>, problem: ParamProblem) -> Self {
        Self {
            field: field.into(),
            problem,
        }
    }
}
