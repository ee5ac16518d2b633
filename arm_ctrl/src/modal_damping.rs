//! Damping of the Cartesian PD (eq. 8) from the operational-space inertia: the "double
//! diagonalisation" used on the DLR light-weight arms (Albu-Schäffer, Ott, Frese, Hirzinger,
//! ICRA 2003). A diagonal `K_D` on a coupled `Λ` damps some directions far more than critically:
//! their real poles at `k_D / Λ_min` are what put the 1 kHz loop at its sampling limit, while
//! others ring. Instead, with `Λ = L Lᵀ` and `L⁻¹ K_P L⁻ᵀ = U diag(ω²) Uᵀ`, the modal coordinates
//! `y = Uᵀ Lᵀ x` decouple `Λ ẍ + K_D ẋ + K_P x = 0` into `ÿ_i + 2 ζ ω_i ẏ_i + ω_i² y_i = 0` for
//! `K_D = L U diag(2 ζ ω) Uᵀ Lᵀ`: every task mode gets the damping ratio `ζ`, no more.
//! `K_D` is symmetric positive semi-definite (positive definite where `K_P` is), so eq. (14)'s
//! dissipation argument holds unchanged.

use crate::operational_space_inertia::SingularInertia;
use nalgebra::{Matrix6, Vector6};

/// `K_D` giving every mode of `Λ ẍ + K_D ẋ + K_P x = 0` the damping ratio `zeta`.
pub fn modal_damping(
    lambda: &Matrix6<f64>,
    kp: &Matrix6<f64>,
    zeta: f64,
) -> Result<Matrix6<f64>, SingularInertia> {
    let l = lambda.cholesky().ok_or(SingularInertia)?.l();
    let l_inv = l.try_inverse().ok_or(SingularInertia)?;
    let k = l_inv * kp * l_inv.transpose();
    let k = (k + k.transpose()) * 0.5;
    let eig = k.symmetric_eigen();
    let w: Vector6<f64> = eig.eigenvalues.map(|e| 2.0 * zeta * e.max(0.0).sqrt());
    let lu = l * eig.eigenvectors;
    let d = lu * Matrix6::from_diagonal(&w) * lu.transpose();
    Ok((d + d.transpose()) * 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::loop_margin::task_modes;
    use control_types::PdGains;

    #[test]
    fn every_mode_gets_the_damping_ratio_asked_for() {
        // A coupled, anisotropic inertia (the kind the arm's wrist has) and diagonal stiffness.
        let a = Matrix6::from_fn(|r, c| ((r * 7 + c * 3) % 5) as f64 * 0.1 - 0.2);
        let lambda = a * a.transpose()
            + Matrix6::from_diagonal(&Vector6::new(7.0, 7.0, 11.0, 0.03, 0.05, 0.02));
        let kp = Matrix6::from_diagonal(&Vector6::new(300.0, 300.0, 300.0, 10.0, 10.0, 10.0));
        for zeta in [0.7, 1.0] {
            let kd = modal_damping(&lambda, &kp, zeta).unwrap();
            assert!((kd - kd.transpose()).amax() < 1e-12);
            assert!(kd.symmetric_eigenvalues().min() > 0.0);
            let g = PdGains::new(kp, kd).unwrap();
            for (w, z) in task_modes(&lambda, &g) {
                assert!((z - zeta).abs() < 1e-6, "mode {w} rad/s has zeta {z}");
            }
        }
    }

    #[test]
    fn on_a_diagonal_inertia_it_is_the_textbook_critical_damping() {
        let lambda = Matrix6::from_diagonal(&Vector6::new(2.0, 3.0, 4.0, 0.1, 0.2, 0.3));
        let kp = Matrix6::from_diagonal(&Vector6::new(50.0, 60.0, 70.0, 5.0, 6.0, 7.0));
        let kd = modal_damping(&lambda, &kp, 1.0).unwrap();
        for i in 0..6 {
            let want = 2.0 * (kp[(i, i)] * lambda[(i, i)]).sqrt();
            assert!(
                (kd[(i, i)] - want).abs() < 1e-10,
                "{i}: {} vs {want}",
                kd[(i, i)]
            );
        }
        assert_eq!(
            modal_damping(&Matrix6::zeros(), &kp, 1.0),
            Err(SingularInertia)
        );
    }
}
