//! The coordinates, frames and sign conventions of the whole project, in one place.
//!
//! This is the paper's inertial-frame formulation of eq. (1)-(2).
//!
//! * **World** is the inertial frame. Gravity, when non-zero, is a world vector
//!   ([`crate::Model::gravity`], zero by default: orbit).
//! * **Base frame**: origin at the centre of mass of the floating base (the URDF root link with
//!   every link fixed to it), axes those of the root link.
//! * **Configuration** ([`Configuration`]): `base_pos`, the base centre of mass in world (m);
//!   `base_quat`, the unit quaternion `(w, x, y, z)` that maps base coordinates to world;
//!   `q`, the joint angles (rad), URDF order from the base outward.
//! * **Generalized velocity** `nu` (length `nv = 6 + nj`): `[v_b (3); omega_b (3); dq (nj)]`,
//!   with `v_b` the velocity of the base centre of mass in world (m/s), `omega_b` the base
//!   angular velocity in world (rad/s), `dq` the joint rates (rad/s). This is `[xdot_b; qdot]`
//!   of eq. (1).
//! * **Generalized acceleration**: the time derivative of `nu` component by component:
//!   `[a_b; alpha_b; ddq]`, world frame.
//! * **Generalized force** (length `nv`): `[f_b (3); n_b (3); tau (nj)]`, where `F_b = [f_b; n_b]`
//!   is the wrench on the base at its centre of mass in world coordinates (N, N m) and `tau` the
//!   joint torques (N m). `F_b . xdot_b + tau . dq` is the power delivered to the robot (W).
//! * **End-effector twist** `xdot_m` (eq. 2) `= [v_ee; omega_ee]`: velocity of the end-effector
//!   frame origin and angular velocity, both in world; `J_b` (6x6) and `J_m` (6xnj) map `xdot_b`
//!   and `dq` to it.
//! * Equations of motion (1): `H(x) nu_dot + c(x, nu) = [F_b; tau]` with `H` and `c` in these
//!   coordinates. Because the angular part of `nu` is a world-frame angular velocity (not the
//!   derivative of any coordinate), `c` is what the inverse dynamics return at zero generalized
//!   acceleration; `1/2 nu^T H nu` is the kinetic energy and its rate is the input power above.
//!
//! Internally the algorithms run in body coordinates with Featherstone's `[angular; linear]`
//! spatial vectors; only the public functions convert to and from the convention above.

use crate::Model;
use nalgebra::{DVector, UnitQuaternion, Vector3};

/// Configuration of the floating-base robot (see the module docs for frames and units).
#[derive(Clone, Debug, PartialEq)]
pub struct Configuration {
    pub base_pos: Vector3<f64>,
    pub base_quat: UnitQuaternion<f64>,
    pub q: DVector<f64>,
}

impl Configuration {
    /// Base at the world origin, aligned with world, all joints at zero.
    pub fn neutral(model: &Model) -> Self {
        Self {
            base_pos: Vector3::zeros(),
            base_quat: UnitQuaternion::identity(),
            q: DVector::zeros(model.nj()),
        }
    }

    /// Moves along the generalized velocity `nu` for `dt` seconds, holding it constant: the base
    /// orientation through the exponential map of the world angular velocity
    /// (`R <- exp([omega dt]x) R`), never by adding to quaternion components.
    pub fn integrate(&mut self, nu: &DVector<f64>, dt: f64) {
        self.base_pos += nu.fixed_rows::<3>(0) * dt;
        let omega: Vector3<f64> = nu.fixed_rows::<3>(3).into_owned();
        self.base_quat = UnitQuaternion::new_normalize(
            *(UnitQuaternion::from_scaled_axis(omega * dt) * self.base_quat).quaternion(),
        );
        self.q.axpy(dt, &nu.rows(6, self.q.len()), 1.0);
    }
}

/// Splits a generalized vector into its base-linear, base-angular and joint parts.
pub fn split(nu: &DVector<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        nu.fixed_rows::<3>(0).into_owned(),
        nu.fixed_rows::<3>(3).into_owned(),
    )
}
