//! Position error (eq. 4) and stacked pose error `Δx = [Δp; Δφ]` (eqs. 5-6).

use crate::orientation_error::orientation_error;
use nalgebra::{UnitQuaternion, Vector3, Vector6};

/// `Δp = p_d − p` (eq. 4), world frame, metres.
pub fn position_error(p_desired: &Vector3<f64>, p_actual: &Vector3<f64>) -> Vector3<f64> {
    p_desired - p_actual
}

/// `Δx = [Δp; Δφ]` (eq. 5 for the end-effector, eq. 6 for the base): world frame, m and rad.
/// Orientations map body to world coordinates.
pub fn pose_error(
    p_desired: &Vector3<f64>,
    q_desired: &UnitQuaternion<f64>,
    p_actual: &Vector3<f64>,
    q_actual: &UnitQuaternion<f64>,
) -> Vector6<f64> {
    let dp = position_error(p_desired, p_actual);
    let dphi = orientation_error(q_desired, q_actual);
    Vector6::new(dp.x, dp.y, dp.z, dphi.x, dphi.y, dphi.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stacks_position_then_orientation() {
        let p_d = Vector3::new(1.0, 2.0, 3.0);
        let p = Vector3::new(0.5, 2.5, 3.0);
        let q_d = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.2);
        let q = UnitQuaternion::identity();
        let dx = pose_error(&p_d, &q_d, &p, &q);
        let s = 0.2_f64.sin();
        assert_close!(dx, Vector6::new(0.5, -0.5, 0.0, s, 0.0, 0.0), 1e-15);
    }
}
