//! Composite rigid-body algorithm: the mass matrix `H` of eq. (1).

use crate::spatial::{Force, skew};
use crate::{Configuration, Data, Model};
use nalgebra::{DMatrix, Matrix3};

/// Mass matrix `H` (symmetric, `nv x nv`) at `cfg`, into `data.h`, in the world convention
/// of [`crate::conventions`]: `1/2 nu^T H nu` is the kinetic energy.
///
/// Featherstone's CRBA (RBDA, Table 6.2) in body frames, with the floating base as a 6-dof
/// root: composite inertias `Y_i` accumulate towards the base, and the composite force `Y_i S_i`
/// of each joint is carried up its chain, giving `H_ij = S_j . F` at each ancestor and the base
/// rows at the root. (Pinocchio's one-frame variant, with every `H_ij` a dot product, measured
/// slower here: moving every inertia and axis to one frame costs more than the 21 force
/// transforms of this 7-joint chain.) Fills `data.li_m` and `data.ycrb`.
pub fn crba<'a>(model: &Model, data: &'a mut Data, cfg: &Configuration) -> &'a DMatrix<f64> {
    let nb = model.bodies.len();
    let r = *cfg.base_quat.to_rotation_matrix().matrix();
    for (i, body) in model.bodies.iter().enumerate() {
        data.ycrb[i] = body.inertia;
        if i > 0 {
            data.li_m[i] = crate::kinematics::joint_transform(body, cfg.q[i - 1]);
        }
    }
    for i in (1..nb).rev() {
        let parent = model.bodies[i].parent.unwrap_or(0);
        let (head, tail) = data.ycrb.split_at_mut(i);
        let y = data.li_m[i].act_inertia(&tail[0]);
        head[parent] += y;
    }
    for i in 1..nb {
        let body = &model.bodies[i];
        let ci = 5 + i;
        // Y_i S_i for a revolute joint: the first three columns of the spatial inertia times
        // the axis.
        let y = &data.ycrb[i];
        let s = &body.axis;
        let mut f = Force::new(y.io * s, -y.h.cross(s));
        let mut col = data.h.column_mut(ci);
        col[ci] = s.dot(&f.angular);
        let mut j = i;
        while let Some(p) = model.bodies[j].parent {
            f = data.li_m[j].act_force(&f);
            j = p;
            if j == 0 {
                break;
            }
            col[5 + j] = model.bodies[j].axis.dot(&f.angular);
        }
        // Base rows: the composite force in base coordinates, rotated to world.
        col.fixed_rows_mut::<3>(0).copy_from(&(r * f.linear));
        col.fixed_rows_mut::<3>(3).copy_from(&(r * f.angular));
    }
    // Joints on different branches of a tree do not couple: those entries are never written
    // and keep the zeros `Data::new` put there.
    // Base block: the composite inertia of the whole robot about the base centre of mass,
    // rotated to world and reordered to [linear; angular].
    let y0 = data.ycrb[0];
    let hx = skew(&(r * y0.h));
    let io = r * y0.io * r.transpose();
    data.h
        .fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * y0.mass));
    data.h
        .fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&hx.transpose());
    data.h.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx);
    data.h.fixed_view_mut::<3, 3>(3, 3).copy_from(&io);
    data.h.fill_lower_triangle_with_upper_triangle();
    &data.h
}
