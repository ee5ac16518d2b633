//! The end-effector's operational-space inertia `Λ = (J H⁻¹ Jᵀ)⁻¹`: the inertia the Cartesian PD
//! of eq. (8) pushes against, and so what its gains must be chosen from.
//!
//! `H` is the mass matrix of eq. (1) (`nv × nv`, world convention of `model::conventions`) and
//! `J` the Jacobian from the generalized velocity to the end-effector twist. For the robot on a
//! floating base `J = [J_b  J_m]` (eq. 2): the end effector then also moves the base, and `Λ` is
//! smaller than with the base held. Holding the base is `J = [0  J_m]` with `H_m` alone, i.e.
//! [`operational_space_inertia_fixed_base`].

use nalgebra::{DMatrix, Matrix6};
use thiserror::Error;

/// `J H⁻¹ Jᵀ` is singular: the end effector cannot move in some direction (a kinematic
/// singularity) or `H` is not positive definite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error(
    "the operational-space inertia is singular (J H^-1 J^T not invertible): a singular arm configuration or a mass matrix that is not positive definite"
)]
pub struct SingularInertia;

/// `Λ = (J H⁻¹ Jᵀ)⁻¹` for the end-effector Jacobian `j` (6 × nv) and mass matrix `h` (nv × nv).
pub fn operational_space_inertia(
    h: &DMatrix<f64>,
    j: &DMatrix<f64>,
) -> Result<Matrix6<f64>, SingularInertia> {
    if j.nrows() != 6 || j.ncols() != h.ncols() || h.nrows() != h.ncols() {
        return Err(SingularInertia);
    }
    let chol = h.clone().cholesky().ok_or(SingularInertia)?;
    let h_inv_jt = chol.solve(&j.transpose());
    let inv = j * h_inv_jt;
    let inv = Matrix6::from_fn(|r, c| 0.5 * (inv[(r, c)] + inv[(c, r)]));
    inv.cholesky().map(|c| c.inverse()).ok_or(SingularInertia)
}

/// `Λ` with the base held still: `(J_m H_m⁻¹ J_mᵀ)⁻¹`, `H_m` the arm block of eq. (1).
pub fn operational_space_inertia_fixed_base(
    h: &DMatrix<f64>,
    j_m: &DMatrix<f64>,
) -> Result<Matrix6<f64>, SingularInertia> {
    let n = j_m.ncols();
    if h.nrows() < n + 6 {
        return Err(SingularInertia);
    }
    let h_m = h.view((6, 6), (n, n)).into_owned();
    operational_space_inertia(&h_m, j_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_mass_seen_through_the_identity_is_its_mass() {
        let h = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            2.0, 2.0, 2.0, 0.5, 0.5, 0.5,
        ]));
        let j = DMatrix::identity(6, 6);
        let l = operational_space_inertia(&h, &j).unwrap();
        for i in 0..6 {
            assert!((l[(i, i)] - h[(i, i)]).abs() < 1e-12);
        }
    }

    #[test]
    fn a_body_behind_a_free_joint_feels_only_its_own_mass() {
        // Two bodies on one axis joined by an unactuated prismatic joint, the end effector on
        // the second: pushed there, only the second body's mass is felt.
        let (m1, m2) = (3.0, 1.0);
        // Generalized coordinates (x_b, q), x_2 = x_b + q: H = [[m1 + m2, m2], [m2, m2]].
        let h = DMatrix::from_row_slice(2, 2, &[m1 + m2, m2, m2, m2]);
        let h6 = {
            let mut m = DMatrix::identity(7, 7);
            m.view_mut((0, 0), (2, 2)).copy_from(&h);
            m
        };
        let mut j = DMatrix::zeros(6, 7);
        j[(0, 0)] = 1.0;
        j[(0, 1)] = 1.0;
        for i in 1..6 {
            j[(i, i + 1)] = 1.0;
        }
        let l = operational_space_inertia(&h6, &j).unwrap();
        // J H^-1 J^T = (m2 - 2 m2 + m1 + m2) / (m1 m2) = 1 / m2.
        assert!((l[(0, 0)] - m2).abs() < 1e-12, "{}", l[(0, 0)]);
        let singular = DMatrix::zeros(6, 7);
        assert_eq!(
            operational_space_inertia(&h6, &singular),
            Err(SingularInertia)
        );
    }
}
