//! What the arm controller (eqs. 3-8, 15) and the base controller (eqs. 9, 16) share, so that
//! neither depends on the other: the pose error `Δx = [Δp; Δφ]` of eqs. (3)-(6), and the
//! validated PD gains `K_P`, `K_D` with their scenario-file form.
//!
//! Conventions (those of `arm_ctrl`): world frame; orientations are `UnitQuaternion<f64>`
//! mapping body to world coordinates; 6-vectors `[translation; rotation]`; `Δφ = sin θ · axis`,
//! positive when the controller must turn positively about that axis to reach the goal.
//!
//! It must not know either controller's loop, nor processes or transport.
#![cfg_attr(test, allow(clippy::unwrap_used))]

/// `assert_close!` for the tests of this crate and of the controllers above it (one copy).
#[doc(hidden)]
#[macro_use]
pub mod test_util;

mod gains;
mod orientation_error;
mod param_error;
mod pose_error;

pub use gains::{PdGains, PdGainsConfig};
pub use orientation_error::orientation_error;
pub use param_error::{ParamError, ParamProblem};
pub use pose_error::{pose_error, position_error};
