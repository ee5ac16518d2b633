//! The base's mobility with the arm's joints free: `A = (H⁻¹)_bb`, the 6 × 6 block of the
//! inverse of eq. (1)'s mass matrix on the base's coordinates. It maps a wrench impulse on the
//! base to the base's velocity change, `Δẋ_b = A F_b Δt`, when nothing else acts within that
//! time; `M_i = 1 / A_ii` is the base's apparent inertia along dof `i`
//! ([`crate::damping_limit`] says why this one).
//!
//! # Frames
//! The model's generalized velocity is `ν = [v_b; ω_b; q̇]` with `v_b` the velocity of the
//! base centre of mass in world and `ω_b` the base's angular velocity in world, and its
//! generalized force `[f_b; n_b; τ]` with `n_b` about the base centre of mass in world
//! (`model::conventions`). Those are the port's `ẋ_b` and `F_b` component by component
//! (`[x y z rx ry rz]`, world, about the base CoM; crate docs), so `H`'s first six rows and
//! columns are already in the port's coordinates: no transformation. `H` depends on the base
//! orientation and the joint angles, not on the base position.
//!
//! # Cost
//! One CRBA (`model::crba`) and an in-place Cholesky of the `(6 + n) × (6 + n)` matrix with
//! six solves, on buffers allocated at construction: nothing is allocated per period.

use messages::PlantState;
use model::{Configuration, Data, Model};
use nalgebra::{DVector, Matrix6};

/// Computes `(H⁻¹)_bb` at the configuration of a state message, allocation-free.
#[derive(Debug, Clone)]
pub struct BaseMobility {
    model: Model,
    data: Data,
    cfg: Configuration,
    nu: DVector<f64>,
    /// Column-major `nv × nv`: `H`, then its Cholesky factor `L` in the lower triangle.
    factor: Vec<f64>,
    /// Column-major `nv × 6`: the first six columns of the identity, then of `H⁻¹`.
    columns: Vec<f64>,
}

impl BaseMobility {
    /// For the robot `model` (its joint count must be that of the state messages).
    pub fn new(model: Model) -> Self {
        let nv = model.nv();
        Self {
            data: Data::new(&model),
            cfg: Configuration::neutral(&model),
            nu: DVector::zeros(nv),
            factor: vec![0.0; nv * nv],
            columns: vec![0.0; nv * 6],
            model,
        }
    }

    /// `A = (H⁻¹)_bb` at the configuration of `state` (base orientation and joint angles), in
    /// the port's coordinates (1/kg, 1/(kg m), 1/(kg m²) blocks). `None` if `H` is not
    /// positive definite to working precision (a non-finite or degenerate state).
    pub fn at(&mut self, state: &PlantState) -> Option<Matrix6<f64>> {
        model::state_from_message(state, &mut self.cfg, &mut self.nu);
        let h = model::crba(&self.model, &mut self.data, &self.cfg);
        let nv = h.nrows();
        self.factor.copy_from_slice(h.as_slice());
        cholesky_in_place(&mut self.factor, nv)?;
        self.columns.fill(0.0);
        for j in 0..6 {
            let x = &mut self.columns[j * nv..(j + 1) * nv];
            x[j] = 1.0;
            solve_in_place(&self.factor, nv, x);
        }
        let a = Matrix6::from_fn(|i, j| self.columns[j * nv + i]);
        // Symmetric in exact arithmetic; averaged so that its eigenvalues are real to the bit.
        Some((a + a.transpose()) * 0.5)
    }
}

/// `H = L Lᵀ` in place (column-major `n × n`, lower triangle; the upper one is left as it
/// was). `None` if a pivot is not positive and finite.
fn cholesky_in_place(m: &mut [f64], n: usize) -> Option<()> {
    for j in 0..n {
        let mut d = m[j * n + j];
        for k in 0..j {
            d -= m[k * n + j] * m[k * n + j];
        }
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let d = d.sqrt();
        m[j * n + j] = d;
        for i in j + 1..n {
            let mut s = m[j * n + i];
            for k in 0..j {
                s -= m[k * n + i] * m[k * n + j];
            }
            m[j * n + i] = s / d;
        }
    }
    Some(())
}

/// Solves `L Lᵀ x = b` in place, `l` from [`cholesky_in_place`].
fn solve_in_place(l: &[f64], n: usize, x: &mut [f64]) {
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[k * n + i] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[i * n + k] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn cholesky_solve_matches_the_inverse() {
        // A small SPD matrix with couplings.
        let n = 5;
        let b = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
        let h = &b * b.transpose() + DMatrix::identity(n, n) * 3.0;
        let mut f = h.as_slice().to_vec();
        cholesky_in_place(&mut f, n).unwrap();
        let inv = h.clone().try_inverse().unwrap();
        for j in 0..n {
            let mut x = vec![0.0; n];
            x[j] = 1.0;
            solve_in_place(&f, n, &mut x);
            for i in 0..n {
                assert!((x[i] - inv[(i, j)]).abs() < 1e-12, "({i},{j})");
            }
        }
        let mut bad = vec![1.0, 2.0, 2.0, 1.0];
        assert!(cholesky_in_place(&mut bad, 2).is_none());
    }
}
