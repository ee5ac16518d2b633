//! The arm controller's own error: a Jacobian of the wrong shape. Parameter errors
//! (`ParamError`) are `control_types`'.

use thiserror::Error;

/// Shape mismatch between `J_m` (must be 6 × n) and the torque buffer (length n) in eq. (7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error(
    "J_m is {rows}x{cols}, expected 6x{tau_len} to match the torque buffer of length {tau_len}"
)]
pub struct ShapeError {
    pub rows: usize,
    pub cols: usize,
    pub tau_len: usize,
}
