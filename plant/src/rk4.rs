//! Classical fourth-order Runge-Kutta on the configuration manifold (Munthe-Kaas form).
//!
//! Adding to quaternion components would leave the unit sphere and lose the order, so each step
//! writes the base orientation as `R = exp([phi]x) R0` about the orientation `R0` at the start
//! of the step and integrates the local coordinate `phi` in R^3 with
//! `phi_dot = J_l(phi)^-1 omega` (`omega` the world angular velocity, `J_l` the left Jacobian of
//! SO(3)). Everything else (base position, joint angles, velocities) is a plain vector. This is
//! RKMK4: fourth order on SO(3) x R^n. The quaternion is renormalised after every step.

use crate::RobotState;
use model::{Configuration, Data, Model, aba};
use nalgebra::{DVector, UnitQuaternion, Vector3, Vector6};

/// Preallocated RK4 integrator: a step allocates nothing.
#[derive(Clone, Debug)]
pub struct Rk4 {
    /// Stage derivatives of the "position" coordinates `[p; phi; q]` (length nv).
    kx: [DVector<f64>; 4],
    /// Stage derivatives of the velocity `nu` (length nv): accelerations from ABA.
    kv: [DVector<f64>; 4],
    yx: DVector<f64>,
    yv: DVector<f64>,
    stage: Configuration,
    /// Base twist `[v_b; omega_b]` at each stage of the last step.
    base_twist: [Vector6<f64>; 4],
    /// Work of the base wrench over the last step, per dof (J), see [`Rk4::base_work`].
    base_work: Vector6<f64>,
}

/// `J_l(phi)^-1 w`, the rate of the local coordinate for world angular velocity `w`.
#[inline]
fn dexp_inv(phi: &Vector3<f64>, w: &Vector3<f64>) -> Vector3<f64> {
    let t2 = phi.norm_squared();
    let coeff = if t2 < 1e-8 {
        // Series of 1/t^2 - (1 + cos t) / (2 t sin t) = 1/12 + t^2/720 + ...
        1.0 / 12.0 + t2 / 720.0
    } else {
        let t = t2.sqrt();
        1.0 / t2 - (1.0 + t.cos()) / (2.0 * t * t.sin())
    };
    let pw = phi.cross(w);
    w - pw * 0.5 + phi.cross(&pw) * coeff
}

impl Rk4 {
    pub fn new(model: &Model) -> Self {
        let nv = model.nv();
        let z = || DVector::zeros(nv);
        Self {
            kx: [z(), z(), z(), z()],
            kv: [z(), z(), z(), z()],
            yx: z(),
            yv: z(),
            stage: Configuration::neutral(model),
            base_twist: [Vector6::zeros(); 4],
            base_work: Vector6::zeros(),
        }
    }

    /// Advances `state` by `dt` seconds under the generalized force `force = [F_b; tau]`
    /// (world convention), held constant over the step.
    pub fn step(
        &mut self,
        model: &Model,
        data: &mut Data,
        state: &mut RobotState,
        force: &DVector<f64>,
        dt: f64,
    ) {
        let nj = model.nj();
        let q0 = state.cfg.base_quat;
        // Stage inputs as offsets from the start of the step: (yx, yv) = (x0, nu0) + c * k.
        for (s, weight) in [0.0, 0.5, 0.5, 1.0].into_iter().enumerate() {
            self.yv.copy_from(&state.nu);
            self.yx
                .fixed_rows_mut::<3>(0)
                .copy_from(&state.cfg.base_pos);
            self.yx.fixed_rows_mut::<3>(3).fill(0.0);
            self.yx.rows_mut(6, nj).copy_from(&state.cfg.q);
            if s > 0 {
                let c = weight * dt;
                self.yx.axpy(c, &self.kx[s - 1], 1.0);
                self.yv.axpy(c, &self.kv[s - 1], 1.0);
            }
            let phi: Vector3<f64> = self.yx.fixed_rows::<3>(3).into_owned();
            self.stage.base_pos = self.yx.fixed_rows::<3>(0).into_owned();
            self.stage.base_quat = UnitQuaternion::from_scaled_axis(phi) * q0;
            self.stage.q.copy_from(&self.yx.rows(6, nj));
            // Position rates.
            let w: Vector3<f64> = self.yv.fixed_rows::<3>(3).into_owned();
            let kx = &mut self.kx[s];
            kx.copy_from(&self.yv);
            kx.fixed_rows_mut::<3>(3).copy_from(&dexp_inv(&phi, &w));
            // Velocity rates.
            let acc = aba(model, data, &self.stage, &self.yv, force);
            self.kv[s].copy_from(acc);
            self.base_twist[s] = self.yv.fixed_rows::<6>(0).into_owned();
        }
        // The base port's power F_b,i nu_i at the same stages, with the same weights: the work
        // the plant's own integrator does through the port (F_b held over the step).
        let t = &self.base_twist;
        self.base_work = Vector6::from_fn(|i, _| {
            force[i] * (dt / 6.0) * (t[0][i] + 2.0 * t[1][i] + 2.0 * t[2][i] + t[3][i])
        });
        let h6 = dt / 6.0;
        // x1 = x0 + dt/6 (k1 + 2 k2 + 2 k3 + k4), the same for nu.
        self.yx
            .fixed_rows_mut::<3>(0)
            .copy_from(&state.cfg.base_pos);
        self.yx.fixed_rows_mut::<3>(3).fill(0.0);
        self.yx.rows_mut(6, nj).copy_from(&state.cfg.q);
        for (s, w) in [1.0, 2.0, 2.0, 1.0].iter().enumerate() {
            self.yx.axpy(h6 * w, &self.kx[s], 1.0);
            state.nu.axpy(h6 * w, &self.kv[s], 1.0);
        }
        let phi: Vector3<f64> = self.yx.fixed_rows::<3>(3).into_owned();
        state.cfg.base_pos = self.yx.fixed_rows::<3>(0).into_owned();
        let q = UnitQuaternion::from_scaled_axis(phi) * q0;
        state.cfg.base_quat = UnitQuaternion::new_normalize(*q.quaternion());
        state.cfg.q.copy_from(&self.yx.rows(6, nj));
    }
}

impl Rk4 {
    /// The work the base wrench `F_b = force[0..6]` did on the base over the last [`Rk4::step`],
    /// per dof `[x, y, z, rx, ry, rz]` (J; world, torque about the CoM): the RK4 quadrature of
    /// the power `F_b,i nu_i(t)` over the stages of that step. For the translation dofs it is
    /// `F_b,i` times the step's displacement, to round-off.
    pub fn base_work(&self) -> Vector6<f64> {
        self.base_work
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `dexp_inv` inverts the left Jacobian: d/dt exp(phi(t)) = [w] exp(phi), checked by
    /// finite differences.
    #[test]
    fn dexp_inv_matches_the_exponential_map() {
        for phi in [
            Vector3::new(0.3, -0.7, 1.1),
            Vector3::new(1e-6, 2e-6, -1e-6),
            Vector3::zeros(),
        ] {
            let w = Vector3::new(0.4, 0.1, -0.9);
            let rate = dexp_inv(&phi, &w);
            let h = 1e-6;
            let rp = UnitQuaternion::from_scaled_axis(phi + rate * h);
            let rm = UnitQuaternion::from_scaled_axis(phi - rate * h);
            // 2 imag(q) = angle * axis up to O(angle^3), without acos cancellation.
            let w_fd = (rp * rm.inverse()).quaternion().imag() * 2.0 / (2.0 * h);
            assert!((w_fd - w).norm() < 1e-6, "{phi:?}: {w_fd:?}");
        }
    }
}
