//! The arm controller as one node runs it: plant state in, joint torques out, every `T_m`.

use crate::{ArmController, ArmInput};
use messages::{ARM_DOF, ArmCommand, PlantState};
use model::{Configuration, Data, Model, ee_twist, jacobians};
use nalgebra::{DVector, Rotation3, UnitQuaternion};

/// Kinematics (eq. 2) and the Cartesian PD with transposed Jacobian (eqs. 7, 15) on one
/// message. Preallocated: [`ArmUnit::step`] does not allocate.
pub struct ArmUnit {
    model: Model,
    data: Data,
    controller: ArmController,
    cfg: Configuration,
    nu: DVector<f64>,
}

impl ArmUnit {
    /// `model` must have [`ARM_DOF`] joints (checked by the scenario loader).
    pub fn new(model: Model, controller: ArmController) -> Self {
        let data = Data::new(&model);
        let cfg = Configuration::neutral(&model);
        let nu = DVector::zeros(model.nv());
        Self {
            model,
            data,
            controller,
            cfg,
            nu,
        }
    }

    pub fn controller(&self) -> &ArmController {
        &self.controller
    }

    /// One period: `tau = J_m^T F_m` with `F_m = K_Pm dx_m - K_Dm xdot_m`.
    pub fn step(&mut self, state: &PlantState) -> ArmCommand {
        model::state_from_message(state, &mut self.cfg, &mut self.nu);
        jacobians(&self.model, &mut self.data, &self.cfg);
        let input = ArmInput {
            position: self.data.ee.translation,
            orientation: UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                self.data.ee.rotation,
            )),
            twist: ee_twist(&self.data, &self.nu),
        };
        let mut tau = [0.0; ARM_DOF];
        // The shapes are fixed at construction (6 x ARM_DOF), so this cannot fail; a zero
        // torque is the safe answer if it ever did.
        let out = match self
            .controller
            .update_with_torque(&input, &self.data.jm, &mut tau)
        {
            Ok(out) => out,
            Err(_) => {
                tau = [0.0; ARM_DOF];
                self.controller.update(&input)
            }
        };
        ArmCommand {
            tick: state.tick,
            state_tick: state.tick,
            stamp_ns: 0,
            state_stamp_ns: state.stamp_ns,
            tau,
            f_m: out.f_m.into(),
            ee_pos: input.position.into(),
        }
    }
}
