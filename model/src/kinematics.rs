//! Forward kinematics: body poses in world and body twists.

use crate::spatial::{Motion, Se3};
use crate::{AxisKind, Body, Configuration, Data, JointKind, Model};
use nalgebra::{DVector, Matrix3, Vector3};

/// Pose of a body in its parent at joint coordinate `qi`: the URDF placement followed by a
/// rotation of `qi` (rad) about the joint axis, or for a prismatic joint a translation of `qi`
/// (m) along it.
///
/// Most URDF axes are a coordinate axis; then the rotation only mixes two columns of the
/// placement (12 flops instead of Rodrigues' formula and a 3x3 product).
#[inline]
pub fn joint_transform(body: &Body, qi: f64) -> Se3 {
    let a = &body.placement.rotation;
    if body.kind == JointKind::Prismatic {
        return Se3::new(*a, body.placement.translation + a * (body.axis * qi));
    }
    let rotation = match body.axis_kind {
        AxisKind::Coordinate { index, sign } => {
            let (s, c) = (qi * sign).sin_cos();
            // Rotation about e_k mixes the two other columns k1 = k+1, k2 = k+2 (cyclic).
            let k1 = (index + 1) % 3;
            let k2 = (index + 2) % 3;
            let c1 = a.column(k1) * c + a.column(k2) * s;
            let c2 = a.column(k2) * c - a.column(k1) * s;
            let mut r = *a;
            r.set_column(k1, &c1);
            r.set_column(k2, &c2);
            r
        }
        AxisKind::General => a * axis_rotation(&body.axis, qi),
    };
    Se3::new(rotation, body.placement.translation)
}

/// The rotation by `angle` (rad) about the unit vector `k` (Rodrigues' formula).
#[inline]
fn axis_rotation(k: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let kx = crate::spatial::skew(k);
    Matrix3::identity() * c + kx * s + (k * k.transpose()) * (1.0 - c)
}

/// The motion of a joint alone (no placement) at coordinate `qi`: a rotation about `axis` or
/// a translation along it. The URDF reader locks joints with it.
pub fn joint_motion_transform(kind: JointKind, axis: &Vector3<f64>, qi: f64) -> Se3 {
    match kind {
        JointKind::Revolute => Se3::new(axis_rotation(axis, qi), Vector3::zeros()),
        JointKind::Prismatic => Se3::new(Matrix3::identity(), axis * qi),
    }
}

/// [`joint_transform`] written in place (same arithmetic): copying a returned `Se3` into the
/// workspace stalls, the copy's wide loads waiting on the narrow stores that built it.
#[inline]
pub fn joint_transform_into(body: &Body, qi: f64, out: &mut Se3) {
    let a = &body.placement.rotation;
    if body.kind == JointKind::Prismatic {
        out.rotation = *a;
        out.translation = body.placement.translation + a * (body.axis * qi);
        return;
    }
    out.translation = body.placement.translation;
    match body.axis_kind {
        AxisKind::Coordinate { index, sign } => {
            let (s, c) = (qi * sign).sin_cos();
            let k1 = (index + 1) % 3;
            let k2 = (index + 2) % 3;
            for r in 0..3 {
                let (x, y) = (a[(r, k1)], a[(r, k2)]);
                out.rotation[(r, k1)] = x * c + y * s;
                out.rotation[(r, k2)] = y * c - x * s;
                out.rotation[(r, index)] = a[(r, index)];
            }
        }
        AxisKind::General => out.rotation = joint_transform(body, qi).rotation,
    }
}

/// Pose of the base frame (at the base centre of mass) in world.
#[inline]
pub fn base_pose(cfg: &Configuration) -> Se3 {
    Se3::from_quaternion(&cfg.base_quat, cfg.base_pos)
}

/// Fills `data.li_m` (body in parent) and `data.o_m` (body in world), and `data.ee`.
pub fn forward_kinematics(model: &Model, data: &mut Data, cfg: &Configuration) {
    data.o_m[0] = base_pose(cfg);
    data.li_m[0] = data.o_m[0];
    for (i, body) in model.bodies.iter().enumerate().skip(1) {
        let parent = body.parent.unwrap_or(0);
        data.li_m[i] = joint_transform(body, cfg.q[i - 1]);
        data.o_m[i] = data.o_m[parent] * data.li_m[i];
    }
    let frame = &model.frames[model.ee_frame];
    data.ee = data.o_m[frame.body] * frame.placement;
}

/// Base twist in base coordinates from the world-frame generalized velocity. The base origin
/// is its centre of mass, so the linear part is the same velocity, only rotated.
#[inline]
pub fn base_twist_body(cfg: &Configuration, nu: &DVector<f64>) -> Motion {
    let r = cfg.base_quat.to_rotation_matrix();
    let v = nu.fixed_rows::<3>(0).into_owned();
    let w = nu.fixed_rows::<3>(3).into_owned();
    Motion::new(
        r.inverse_transform_vector(&w),
        r.inverse_transform_vector(&v),
    )
}

/// Fills `data.li_m` and the body twists `data.v` (body coordinates); `data.o_m` is not
/// touched except for the base. Shared by RNEA, ABA and the energy functions.
pub fn velocity_pass(model: &Model, data: &mut Data, cfg: &Configuration, nu: &DVector<f64>) {
    data.o_m[0] = base_pose(cfg);
    data.li_m[0] = data.o_m[0];
    data.v[0] = base_twist_body(cfg, nu);
    for (i, body) in model.bodies.iter().enumerate().skip(1) {
        let parent = body.parent.unwrap_or(0);
        joint_transform_into(body, cfg.q[i - 1], &mut data.li_m[i]);
        let mut v = data.li_m[i].inv_act_motion(&data.v[parent]);
        body.add_joint_motion(&mut v, nu[5 + i]);
        data.v[i] = v;
    }
}

/// Gravity in every body's coordinates (needs `data.li_m` and the base pose).
pub fn gravity_pass(model: &Model, data: &mut Data) {
    data.g[0] = data.o_m[0].rotation.tr_mul(&model.gravity);
    for (i, body) in model.bodies.iter().enumerate().skip(1) {
        let parent = body.parent.unwrap_or(0);
        data.g[i] = data.li_m[i].rotation.tr_mul(&data.g[parent]);
    }
}
