//! Kinetic energy, the storage function of eq. (11) without the controller springs.

use crate::kinematics::velocity_pass;
use crate::{Configuration, Data, Model};
use nalgebra::DVector;

/// Kinetic energy `1/2 nu^T H nu` (J), as the sum of the bodies' energies.
pub fn kinetic_energy(
    model: &Model,
    data: &mut Data,
    cfg: &Configuration,
    nu: &DVector<f64>,
) -> f64 {
    velocity_pass(model, data, cfg, nu);
    model
        .bodies
        .iter()
        .zip(&data.v)
        .map(|(b, v)| b.inertia.kinetic_energy(v))
        .sum()
}

/// Potential energy of gravity, `-sum m_i g . c_i` (J); zero in orbit. Needs world poses
/// (`forward_kinematics`) first.
pub fn potential_energy(model: &Model, data: &Data) -> f64 {
    model
        .bodies
        .iter()
        .zip(&data.o_m)
        .map(|(b, m)| {
            let h_world = m.rotation * b.inertia.h + m.translation * b.inertia.mass;
            -model.gravity.dot(&h_world)
        })
        .sum()
}
