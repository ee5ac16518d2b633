//! Base Jacobian `J_b` of eq. (2) and its transpose acting on the arm wrench (coupling term of
//! eq. 9).

use nalgebra::{Matrix6, Vector3, Vector6};

/// `J_b = [[I, −[r]×], [0, I]]` (eq. 2): end-effector twist contribution of the base twist
/// `[v_com; ω]`, i.e. `v_ee = v_com + ω × r`, `ω_ee = ω`.
/// `r = p_ee − p_base_com`, world frame, metres.
pub fn base_jacobian(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut j = Matrix6::identity();
    j.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-r.cross_matrix()));
    j
}

/// `J_bᵀ F_m = [f; r × f + n]`: the arm wrench `F_m = [f; n]` (at the end-effector, world)
/// moved to the base CoM. Same as `base_jacobian(r).transpose() * f_m` without the matrix.
pub fn base_jacobian_transpose_wrench(r: &Vector3<f64>, f_m: &Vector6<f64>) -> Vector6<f64> {
    let f = Vector3::new(f_m[0], f_m[1], f_m[2]);
    let n = Vector3::new(f_m[3], f_m[4], f_m[5]);
    let t = r.cross(&f) + n;
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: Vector3<f64> = Vector3::new(0.7, -0.2, 1.3);

    #[test]
    fn maps_base_twist_to_ee_twist() {
        let v = Vector3::new(0.1, 0.2, -0.3);
        let w = Vector3::new(0.5, -1.0, 0.25);
        let xb = Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        let xe = base_jacobian(&R) * xb;
        let ve = v + w.cross(&R);
        assert_close!(xe, Vector6::new(ve.x, ve.y, ve.z, w.x, w.y, w.z), 1e-15);
    }

    #[test]
    fn transpose_matches_matrix_and_conserves_power() {
        let f = Vector6::new(3.0, -1.0, 2.0, 0.4, 0.0, -0.6);
        let xb = Vector6::new(0.1, 0.2, -0.3, 0.5, -1.0, 0.25);
        let jt_f = base_jacobian_transpose_wrench(&R, &f);
        assert_close!(jt_f, base_jacobian(&R).transpose() * f, 1e-14);
        // (J_b ẋ_b) · F = ẋ_b · (J_bᵀ F)
        let p_ee = (base_jacobian(&R) * xb).dot(&f);
        approx::assert_relative_eq!(p_ee, xb.dot(&jt_f), epsilon = 1e-14);
        // Hand value: r × f = (0.7,-0.2,1.3) × (3,-1,2) = (0.9, 2.5, -0.1)
        assert_close!(jt_f, Vector6::new(3.0, -1.0, 2.0, 1.3, 2.5, -0.7), 1e-14);
    }
}
