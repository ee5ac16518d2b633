//! Orientation error Δφ, eq. (3).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Orientation error `Δφ = 2 Eᵀ ε` of eq. (3), a world-frame vector.
///
/// `R_φ = R_d Rᵀ` is the rotation, expressed in the world frame, that carries the actual
/// orientation `R` onto the desired `R_d`; `(η, ε)` is its unit quaternion and
/// `E = η I₃ − [ε]×`. Since `[ε]× ε = 0`, `Eᵀ ε = η ε`, hence `Δφ = 2 η ε = sin θ · axis`
/// (θ, axis of `R_φ`): invariant under the quaternion sign flip `q → −q`, ≈ θ·axis for small
/// errors, and zero at θ = π (an unstable equilibrium of the PD law, inherent to this error).
/// Both quaternions map body to world coordinates.
pub fn orientation_error(
    q_desired: &UnitQuaternion<f64>,
    q_actual: &UnitQuaternion<f64>,
) -> Vector3<f64> {
    // Quaternion of R_d R^T.
    let q_phi = q_desired * q_actual.inverse();
    let eta = q_phi.scalar();
    let eps = q_phi.imag();
    let e = Matrix3::identity() * eta - eps.cross_matrix();
    2.0 * e.transpose() * eps
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Quaternion, Unit};

    #[test]
    fn zero_when_aligned() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
        assert_close!(orientation_error(&q, &q), Vector3::zeros(), 1e-15);
    }

    #[test]
    fn equals_sin_theta_axis_in_world_frame() {
        // Desired = actual rotated by θ about a world axis: Δφ = sin θ · axis regardless of R.
        let axis = Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5));
        let theta = 0.8_f64;
        let q = UnitQuaternion::from_euler_angles(0.4, 0.2, -1.3);
        let q_d = UnitQuaternion::from_axis_angle(&axis, theta) * q;
        let dphi = orientation_error(&q_d, &q);
        assert_close!(dphi, axis.into_inner() * theta.sin(), 1e-12);
    }

    #[test]
    fn equals_two_eta_eps_and_sign_invariant() {
        let q_d = UnitQuaternion::from_euler_angles(1.0, 0.5, -0.2);
        let q = UnitQuaternion::from_euler_angles(-0.3, 0.9, 2.0);
        let q_phi = q_d * q.inverse();
        let expected = 2.0 * q_phi.scalar() * q_phi.imag();
        assert_close!(orientation_error(&q_d, &q), expected, 1e-14);
        // q -> -q for either argument represents the same rotation.
        let neg = |u: &UnitQuaternion<f64>| {
            let c = u.into_inner();
            UnitQuaternion::new_unchecked(Quaternion::new(-c.w, -c.i, -c.j, -c.k))
        };
        assert_close!(orientation_error(&neg(&q_d), &q), expected, 1e-14);
        assert_close!(orientation_error(&q_d, &neg(&q)), expected, 1e-14);
    }

    #[test]
    fn sign_points_towards_goal() {
        // Goal is +0.1 rad about world z from identity: error (and so K_P Δφ torque) is +z.
        let q_d = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.1);
        let dphi = orientation_error(&q_d, &UnitQuaternion::identity());
        assert!(dphi.z > 0.0);
        approx::assert_relative_eq!(dphi.z, 0.1_f64.sin(), epsilon = 1e-15);
    }
}
