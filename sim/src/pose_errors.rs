//! Pose errors as the paper plots them (Figs. 2, 3, 10).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// Desired minus actual position (m, world, eq. 4) and the rotation from actual to desired,
/// `R_d R^T`, as yaw, pitch and roll (rad: Z-Y-X angles, the paper's psi, theta, phi) and as one
/// angle (rad).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PoseErrors {
    pub pos: Vector3<f64>,
    pub ypr: [f64; 3],
    pub angle: f64,
}

pub fn pose_errors(
    p_d: &Vector3<f64>,
    q_d: &UnitQuaternion<f64>,
    p: &Vector3<f64>,
    r: &Matrix3<f64>,
) -> PoseErrors {
    let r_err = q_d.to_rotation_matrix() * Rotation3::from_matrix_unchecked(r.transpose());
    let (roll, pitch, yaw) = r_err.euler_angles();
    let q_err = UnitQuaternion::from_rotation_matrix(&r_err);
    PoseErrors {
        pos: p_d - p,
        ypr: [yaw, pitch, roll],
        angle: q_err.angle(),
    }
}
