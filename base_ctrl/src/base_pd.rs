//! Base control law, eq. (9) (continuous) / eq. (16) (sampled at `T_b`).

use nalgebra::{Matrix6, Vector6};

/// `F_b = K_Pb Δx_b − K_Db ẋ_b + J_bᵀ F_m` (eq. 9 / 16).
///
/// `dx_b` = base pose error `[Δp; Δφ]` (goal minus actual, world), `xdot_b` = base twist
/// `[v_com; ω]` (world), `jb_t_fm` = coupling `J_bᵀ F_m` from
/// [`crate::base_jacobian_transpose_wrench`]. Result: wrench on the base at its CoM, world.
pub fn base_pd(
    kp: &Matrix6<f64>,
    kd: &Matrix6<f64>,
    dx_b: &Vector6<f64>,
    xdot_b: &Vector6<f64>,
    jb_t_fm: &Vector6<f64>,
) -> Vector6<f64> {
    kp * dx_b - kd * xdot_b + jb_t_fm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_values() {
        let kp = Matrix6::from_diagonal(&Vector6::new(10.0, 10.0, 10.0, 5.0, 5.0, 5.0));
        let kd = Matrix6::from_diagonal(&Vector6::new(2.0, 2.0, 2.0, 1.0, 1.0, 1.0));
        let dx = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.2, 0.0);
        let xd = Vector6::new(0.0, 1.0, 0.0, 0.0, 0.0, 3.0);
        let c = Vector6::new(0.5, 0.5, 0.5, 0.1, 0.1, 0.1);
        let f = base_pd(&kp, &kd, &dx, &xd, &c);
        assert_close!(f, Vector6::new(10.5, -1.5, 0.5, 0.1, 1.1, -2.9), 1e-14);
    }
}
