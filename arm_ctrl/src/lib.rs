//! Manipulator (end-effector) controller of the multi-rate space robot: the transposed-Jacobian
//! Cartesian PD of De Stefano et al., "An Energy-Based Approach for the Multi-Rate Control of a
//! Manipulator on an Actuated Base", eqs. (3)-(8) and their discrete form (15). It runs at the
//! fast period `T_m`; every function here is allocation-free.
//!
//! # Conventions (fixed for the whole project)
//! - World = inertial frame. Positions are in world coordinates; orientations are
//!   `UnitQuaternion<f64>` mapping body coordinates to world coordinates.
//! - Twist 6-vector = `[v (3, world, m/s); ω (3, world, rad/s)]`.
//! - Wrench 6-vector = `[f (3, world, N); n (3, world, N m)]`, so `wrench · twist` is power (W).
//! - Pose error `Δx = [Δp; Δφ]` (eqs. 4-6): `Δp = p_d − p`, `Δφ = 2 Eᵀ ε` from `R_φ = R_d Rᵀ`
//!   (eq. 3). `Δφ = sin θ · axis` is a world-frame vector, positive when the controller must
//!   turn positively about that axis to reach the goal.
//! - Gains are 6×6 symmetric positive semi-definite matrices, `[translation; rotation]` blocks
//!   (N/m, N s/m; N m/rad, N m s/rad). Scenario files hold their diagonals ([`PdGainsConfig`]).
//! - `F_m = K_P Δx − K_D ẋ` (eq. 8) is the wrench the controller wants to apply at the
//!   end-effector; `τ = J_mᵀ F_m` (eq. 7).
//!
//! It must not know processes, transport or the clock: it is called once a period with a state and
//! returns a command; the node (`nodes::arm_ports`) and `sim` call it the same way.
#![cfg_attr(test, allow(clippy::unwrap_used))]

#[cfg(test)]
#[macro_use]
extern crate control_types;

mod arm_controller;
mod arm_gains_config;
mod arm_unit;
mod cartesian_pd;
mod error;
mod loop_margin;
mod modal_damping;
mod operational_space_inertia;
mod tracking;
mod tracking_pd;
mod transpose_jacobian;

pub use arm_controller::{ArmController, ArmInput, ArmOutput};
pub use arm_gains_config::{ArmDamping, ArmGainsConfig};
pub use arm_unit::ArmUnit;
pub use cartesian_pd::cartesian_pd;
/// The pose error and gains both controllers use (`control_types`), re-exported for the arm's API.
pub use control_types::{
    ParamError, PdGains, PdGainsConfig, orientation_error, pose_error, position_error,
};
pub use error::ShapeError;
pub use loop_margin::{
    LinearizedRobot, LoopDelay, UNIT_MODE_TOL, closed_loop_matrix, delay_margin_periods,
    spectral_radius, task_modes,
};
pub use modal_damping::modal_damping;
pub use operational_space_inertia::{
    SingularInertia, operational_space_inertia, operational_space_inertia_fixed_base,
};
pub use tracking::ArmTracking;
pub use tracking_pd::tracking_pd;
pub use transpose_jacobian::transpose_jacobian_torque;
