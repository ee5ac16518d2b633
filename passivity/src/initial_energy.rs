//! A choice for `E(0)` (eqs. 17, 20): the energy initially stored in the base controller's
//! spring.

use nalgebra::Vector6;

/// Per-dof `½ k_i Δx_i²` (J) for diagonal stiffness `kp_diag` and initial base pose error
/// `dx` (eq. 6). With `E(0) = 0` the observer reads the spring's legitimate discharge as
/// activity; this is the natural initial storage. For rotation dofs it is the small-angle
/// value (the exact potential of the `sin θ` spring is `k (1 − cos θ)`).
pub fn spring_energy_per_dof(kp_diag: &[f64; 6], dx: &Vector6<f64>) -> [f64; 6] {
    let mut e = [0.0; 6];
    for (i, ei) in e.iter_mut().enumerate() {
        *ei = 0.5 * kp_diag[i] * dx[i] * dx[i];
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_k_x_squared() {
        let e = spring_energy_per_dof(
            &[100.0, 0.0, 2.0, 1.0, 1.0, 4.0],
            &Vector6::new(0.1, 5.0, -1.0, 0.0, 0.5, -0.5),
        );
        assert_eq!(e, [0.5, 0.0, 1.0, 0.0, 0.125, 0.5]);
    }
}
