//! Total momentum of the robot: conserved in free flight (no gravity, no base wrench), whatever
//! the joint torques, because those are internal.

use crate::kinematics::velocity_pass;
use crate::spatial::Force;
use crate::{Configuration, Data, Model};
use nalgebra::{DVector, Vector3, Vector6};

/// `[linear momentum (kg m/s); angular momentum about the world origin (kg m^2/s)]`, world.
pub fn momentum(
    model: &Model,
    data: &mut Data,
    cfg: &Configuration,
    nu: &DVector<f64>,
) -> Vector6<f64> {
    velocity_pass(model, data, cfg, nu);
    // Accumulate in the base frame, then move to world once.
    for i in 0..model.bodies.len() {
        let h = model.bodies[i].inertia.apply(&data.v[i]);
        data.f[i] = h;
    }
    for i in (1..model.bodies.len()).rev() {
        let parent = model.bodies[i].parent.unwrap_or(0);
        let fp = data.li_m[i].act_force(&data.f[i]);
        data.f[parent] += fp;
    }
    let total: Force = data.o_m[0].act_force(&data.f[0]);
    let mut out = Vector6::zeros();
    out.fixed_rows_mut::<3>(0).copy_from(&total.linear);
    out.fixed_rows_mut::<3>(3).copy_from(&total.angular);
    out
}

/// Centre of mass of the whole robot in world (m). Needs world poses (`forward_kinematics`).
pub fn center_of_mass(model: &Model, data: &Data) -> Vector3<f64> {
    let mut h = Vector3::zeros();
    for (b, m) in model.bodies.iter().zip(&data.o_m) {
        h += m.rotation * b.inertia.h + m.translation * b.inertia.mass;
    }
    h / model.total_mass()
}
