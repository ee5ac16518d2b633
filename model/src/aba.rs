//! Articulated-body algorithm: forward dynamics of eq. (1), `nu_dot = H^-1 ([F_b; tau] - c)`,
//! in O(n) without forming `H`.

use crate::kinematics::{gravity_pass, velocity_pass};
use crate::spatial::{Force, Motion};
use crate::{Configuration, Data, JointKind, Model};
use nalgebra::{DVector, Vector3};

/// Generalized acceleration produced by the generalized force `gen_force = [F_b; tau]` at
/// `(cfg, nu)`, into `data.ddq` (world convention, see [`crate::conventions`]).
///
/// Featherstone's floating-base ABA (RBDA, Table 9.6) in body coordinates: the base is a
/// 6-dof joint whose 6x6 articulated inertia is solved by Cholesky at the root.
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    cfg: &Configuration,
    nu: &DVector<f64>,
    gen_force: &DVector<f64>,
) -> &'a DVector<f64> {
    velocity_pass(model, data, cfg, nu);
    bias_pass(model, data, nu, gen_force);
    articulated_pass(model, data, gen_force);
    acceleration_pass(model, data);
    &data.ddq
}

/// Per body: the rigid-body inertia as a 6x6 matrix, the bias force `v x* I v` (less gravity)
/// and the velocity-product acceleration `c = v x S qdot`; the external wrench `F_b` on the
/// base, world to base coordinates.
#[inline(always)]
fn bias_pass(model: &Model, data: &mut Data, nu: &DVector<f64>, gen_force: &DVector<f64>) {
    let with_gravity = model.gravity != Vector3::zeros();
    if with_gravity {
        gravity_pass(model, data);
    }
    let r = data.o_m[0].rotation;
    for (i, body) in model.bodies.iter().enumerate() {
        let inertia = &body.inertia;
        let v = data.v[i];
        data.ia[i] = inertia.to_matrix();
        let mut pa = v.cross_force(&inertia.apply(&v));
        if with_gravity {
            pa -= inertia.apply(&Motion::new(Vector3::zeros(), data.g[i]));
        }
        data.f[i] = pa;
        data.c_acc[i] = if body.parent.is_some() {
            v.cross_motion(&body.joint_motion(nu[5 + i]))
        } else {
            Motion::zero()
        };
    }
    // External wrench on the base, world -> base coordinates.
    let fb = Force::new(
        r.tr_mul(&gen_force.fixed_rows::<3>(3).into_owned()),
        r.tr_mul(&gen_force.fixed_rows::<3>(0).into_owned()),
    );
    data.f[0] -= fb;
}

/// Leaves to root: each joint's articulated inertia and bias force, projected past its joint
/// (`U = I^A S`, `D = S^T U`, `u = tau - S^T p^A`) and added to its parent's.
#[inline(always)]
fn articulated_pass(model: &Model, data: &mut Data, gen_force: &DVector<f64>) {
    for i in (1..model.bodies.len()).rev() {
        let body = &model.bodies[i];
        let s = &body.axis;
        let ia = data.ia[i];
        // `S` picks the angular (revolute) or linear (prismatic) half: `U = I^A S` is those
        // three columns times the axis, `D` and `S^T p^A` the same half of `U` and `p^A`.
        let (u_vec, d) = match body.kind {
            JointKind::Revolute => {
                let u_vec = ia.fixed_columns::<3>(0) * s;
                (u_vec, s.dot(&u_vec.fixed_rows::<3>(0)))
            }
            JointKind::Prismatic => {
                let u_vec = ia.fixed_columns::<3>(3) * s;
                (u_vec, s.dot(&u_vec.fixed_rows::<3>(3)))
            }
        };
        let u = gen_force[5 + i] - body.project(&data.f[i]);
        data.u_vec[i] = u_vec;
        data.d[i] = d;
        data.u[i] = u;
        let ia_a = ia - u_vec * (u_vec.transpose() / d);
        let pa = data.f[i].to_vector() + ia_a * data.c_acc[i].to_vector() + u_vec * (u / d);
        let parent = body.parent.unwrap_or(0);
        let m = data.li_m[i];
        data.ia[parent] += m.act_matrix6(&ia_a);
        let fp = m.act_force(&Force::from_vector(&pa));
        data.f[parent] += fp;
    }
}

/// Root to leaves: the base's acceleration from its articulated inertia, then each joint's
/// `qddot`, into `data.ddq` with the base part in world ([`crate::conventions`]).
#[inline(always)]
fn acceleration_pass(model: &Model, data: &mut Data) {
    let r = data.o_m[0].rotation;
    let rhs = -data.f[0].to_vector();
    // The base's articulated inertia is positive definite for any model with a massive base
    // (checked at load), so the Cholesky factorization exists.
    let a0 = match data.ia[0].cholesky() {
        Some(ch) => ch.solve(&rhs),
        None => rhs * f64::NAN,
    };
    data.a[0] = Motion::from_vector(&a0);
    for i in 1..model.bodies.len() {
        let body = &model.bodies[i];
        let parent = body.parent.unwrap_or(0);
        let a = data.li_m[i].inv_act_motion(&data.a[parent]) + data.c_acc[i];
        let ddq = (data.u[i] - data.u_vec[i].dot(&a.to_vector())) / data.d[i];
        let mut a = a;
        body.add_joint_motion(&mut a, ddq);
        data.a[i] = a;
        data.ddq[5 + i] = ddq;
    }
    // Body-frame base acceleration to the world-frame derivative of [v_com; omega].
    let v0 = data.v[0];
    let a0 = data.a[0];
    let a_com = r * (a0.linear + v0.angular.cross(&v0.linear));
    let alpha = r * a0.angular;
    data.ddq.fixed_rows_mut::<3>(0).copy_from(&a_com);
    data.ddq.fixed_rows_mut::<3>(3).copy_from(&alpha);
}
