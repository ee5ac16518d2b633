//! The base and manipulator Jacobians of eq. (2): `xdot_m = J_b xdot_b + J_m qdot`.

use crate::kinematics::forward_kinematics;
use crate::spatial::skew;
use crate::{Configuration, Data, JointKind, Model};
use nalgebra::{DVector, Matrix3, Matrix6, Vector6};

/// Computes `J_b` (6x6) and `J_m` (6 x nj) of eq. (2) into `data.jb`, `data.jm`, and the
/// end-effector pose into `data.ee`.
///
/// Both map to the end-effector twist `[v_ee; omega_ee]` in world (velocity of the
/// end-effector frame origin). With `r = p_ee - p_b`, `J_b = [[I, -[r]x], [0, I]]`; column `j`
/// of `J_m` is `[z_j x (p_ee - p_j); z_j]` for a revolute joint between the base and the end
/// effector, `[z_j; 0]` for a prismatic one, and zero for the others (`z_j` the world joint
/// axis, `p_j` a point on it).
pub fn jacobians(model: &Model, data: &mut Data, cfg: &Configuration) {
    forward_kinematics(model, data, cfg);
    let p_ee = data.ee.translation;
    let r = p_ee - cfg.base_pos;
    data.jb = Matrix6::identity();
    data.jb.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&r)));
    let ee_body = model.frames[model.ee_frame].body;
    for j in 0..model.nj() {
        let b = j + 1;
        let mut col = data.jm.column_mut(j);
        if model.supports(b, ee_body) {
            let z = data.o_m[b].rotation * model.bodies[b].axis;
            match model.bodies[b].kind {
                JointKind::Revolute => {
                    let lin = z.cross(&(p_ee - data.o_m[b].translation));
                    col.fixed_rows_mut::<3>(0).copy_from(&lin);
                    col.fixed_rows_mut::<3>(3).copy_from(&z);
                }
                JointKind::Prismatic => {
                    col.fixed_rows_mut::<3>(0).copy_from(&z);
                    col.fixed_rows_mut::<3>(3).fill(0.0);
                }
            }
        } else {
            col.fill(0.0);
        }
    }
}

/// End-effector twist of eq. (2) from Jacobians already in `data` (call [`jacobians`] first).
pub fn ee_twist(data: &Data, nu: &DVector<f64>) -> Vector6<f64> {
    let xb: Vector6<f64> = nu.fixed_rows::<6>(0).into_owned();
    let mut out = data.jb * xb;
    let nj = data.jm.ncols();
    out.gemv(1.0, &data.jm, &nu.rows(6, nj), 1.0);
    out
}

/// Rotation part of the end-effector pose (convenience for controllers and tests).
pub fn ee_rotation(data: &Data) -> Matrix3<f64> {
    data.ee.rotation
}
