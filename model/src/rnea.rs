//! Recursive Newton-Euler inverse dynamics: the left-hand side of eq. (1).

use crate::kinematics::{gravity_pass, velocity_pass};
use crate::spatial::Motion;
use crate::{Configuration, Data, Model};
use nalgebra::{DVector, Vector3};

/// Generalized force `[F_b; tau] = H nu_dot + c` (eq. 1) that produces the generalized
/// acceleration `nu_dot` at `(cfg, nu)`, into `data.tau` (world convention, see
/// [`crate::conventions`]). Gravity acts on every body.
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    cfg: &Configuration,
    nu: &DVector<f64>,
    nu_dot: &DVector<f64>,
) -> &'a DVector<f64> {
    velocity_pass(model, data, cfg, nu);
    let with_gravity = model.gravity != Vector3::zeros();
    if with_gravity {
        gravity_pass(model, data);
    }
    // World acceleration of the base centre of mass to the body-frame spatial acceleration:
    // d/dt (R^T v) = R^T a - omega_B x v_B.
    let r = data.o_m[0].rotation;
    let v0 = data.v[0];
    let a_com: Vector3<f64> = nu_dot.fixed_rows::<3>(0).into_owned();
    let alpha: Vector3<f64> = nu_dot.fixed_rows::<3>(3).into_owned();
    data.a[0] = Motion::new(
        r.tr_mul(&alpha),
        r.tr_mul(&a_com) - v0.angular.cross(&v0.linear),
    );
    for (i, body) in model.bodies.iter().enumerate() {
        if let Some(parent) = body.parent {
            let s_dq = body.joint_motion(nu[5 + i]);
            let mut a =
                data.li_m[i].inv_act_motion(&data.a[parent]) + data.v[i].cross_motion(&s_dq);
            body.add_joint_motion(&mut a, nu_dot[5 + i]);
            data.a[i] = a;
        }
        let inertia = &body.inertia;
        let v = &data.v[i];
        let mut f = inertia.apply(&data.a[i]) + v.cross_force(&inertia.apply(v));
        if with_gravity {
            f -= inertia.apply(&Motion::new(Vector3::zeros(), data.g[i]));
        }
        data.f[i] = f;
    }
    for i in (1..model.bodies.len()).rev() {
        let body = &model.bodies[i];
        data.tau[5 + i] = body.project(&data.f[i]);
        let parent = body.parent.unwrap_or(0);
        let fp = data.li_m[i].act_force(&data.f[i]);
        data.f[parent] += fp;
    }
    let f0 = data.f[0];
    data.tau.fixed_rows_mut::<3>(0).copy_from(&(r * f0.linear));
    data.tau.fixed_rows_mut::<3>(3).copy_from(&(r * f0.angular));
    &data.tau
}

/// The bias vector `c` of eq. (1) (Coriolis, centrifugal and gravity) at `(cfg, nu)`, into
/// `data.tau`: the inverse dynamics at zero generalized acceleration.
pub fn nonlinear_effects<'a>(
    model: &Model,
    data: &'a mut Data,
    cfg: &Configuration,
    nu: &DVector<f64>,
) -> &'a DVector<f64> {
    // Borrow the workspace's zero vector for the acceleration argument (no allocation).
    let zeros = std::mem::take(&mut data.nu_zero);
    rnea(model, data, cfg, nu, &zeros);
    data.nu_zero = zeros;
    &data.tau
}
