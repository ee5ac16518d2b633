//! Satellite-base controller of the multi-rate space robot (De Stefano et al., eqs. 2, 6, 9
//! and 16). It runs at the slow period `T_b = n T_m`; its output is held (zero-order hold)
//! for the `n` fast ticks in between. Every per-tick function is allocation-free.
//!
//! # Conventions (fixed for the whole project)
//! - World = inertial frame. Positions are in world coordinates; orientations are
//!   `UnitQuaternion<f64>` mapping body coordinates to world coordinates.
//! - Twist 6-vector = `[v (3, world, m/s); ω (3, world, rad/s)]`; for the base `v` is the
//!   velocity of its centre of mass (CoM).
//! - Wrench 6-vector = `[f (3, world, N); n (3, world, N m)]`, so `wrench · twist` is power (W).
//!   `F_b` is the wrench the controller applies TO the base, torque taken about the base CoM.
//! - Pose error `Δx_b = [Δp; Δφ]` (eq. 6), goal minus actual, computed with
//!   [`control_types::pose_error`] (eqs. 3-4): `Δφ = sin θ · axis`, world frame.
//! - `J_b` (eq. 2) maps the base twist to the end-effector twist:
//!   `J_b = [[I, −[r]×], [0, I]]` with `r = p_ee − p_base_com` (world).
//! - Gains: [`PdGains`] / [`PdGainsConfig`] (re-exported from `control_types`), diagonal order
//!   `[x, y, z, rx, ry, rz]`, N/m, N s/m, N m/rad, N m s/rad.
//! - Fast tick `k` counts `T_m` periods since start (k = 0 is the first tick); the slow
//!   controller updates when `k % n == 0`.
//!
//! It must not know processes, transport or the clock, nor the passivity controller: the PC's
//! force is added outside it (eq. 22), where the base wrench is applied.
#![cfg_attr(test, allow(clippy::unwrap_used))]

#[cfg(test)]
#[macro_use]
extern crate control_types;

mod base_controller;
mod base_jacobian;
mod base_pd;
mod base_tracking;
mod base_unit;
mod error;
mod rate_ratio;
mod zero_order_hold;

pub use base_controller::{BaseController, BaseInput, BaseOutput};
pub use base_jacobian::{base_jacobian, base_jacobian_transpose_wrench};
pub use base_pd::base_pd;
pub use base_tracking::eq16_tracking;
pub use base_unit::BaseUnit;
pub use control_types::{ParamError, PdGains, PdGainsConfig, pose_error};
pub use error::BaseError;
pub use rate_ratio::rate_ratio;
pub use zero_order_hold::ZeroOrderHold;
