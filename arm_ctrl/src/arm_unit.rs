//! The arm controller as one node runs it: plant state in, joint torques out, every `T_m`.

use crate::{ArmController, ArmInput, ArmOutput, ArmTracking, transpose_jacobian_torque};
use messages::{ArmCommand, MAX_JOINTS, PlantState};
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
    /// A moving reference (the tracking case); `None`: the controller's constant set-point.
    tracking: Option<ArmTracking>,
}

impl ArmUnit {
    /// `model` must have at most [`MAX_JOINTS`] joints (checked by the scenario loader); the
    /// states it is stepped on must be of that model (the message's `n_joints` is checked where
    /// the run starts).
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
            tracking: None,
        }
    }

    /// Tracks `tracking`'s reference, evaluated at each state's time `t_s`, instead of the
    /// controller's set-point.
    pub fn with_tracking(mut self, tracking: ArmTracking) -> Self {
        self.tracking = Some(tracking);
        self
    }

    pub fn controller(&self) -> &ArmController {
        &self.controller
    }

    /// One period: `tau = J_m^T F_m` with `F_m = K_Pm dx_m - K_Dm xdot_m` (eq. 15), or, with a
    /// moving reference, the tracking law of [`crate::tracking_pd`] at the state's time.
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
        let nj = self.model.nj().min(MAX_JOINTS);
        let mut tau = [0.0; MAX_JOINTS];
        let out = match &self.tracking {
            None => self.regulate(&input, &mut tau[..nj]),
            Some(t) => {
                let out = t.update(self.controller.gains(), state.t_s, &input);
                // Shapes fixed at construction, as in `regulate`.
                if transpose_jacobian_torque(&self.data.jm, &out.f_m, &mut tau[..nj]).is_err() {
                    tau = [0.0; MAX_JOINTS];
                }
                out
            }
        };
        ArmCommand {
            tick: state.tick,
            state_tick: state.tick,
            stamp_ns: 0,
            state_stamp_ns: state.stamp_ns,
            n_joints: nj as u64,
            tau,
            f_m: out.f_m.into(),
            ee_pos: input.position.into(),
        }
    }

    /// Eq. (15) against the constant set-point, `τ` into `tau`.
    fn regulate(&self, input: &ArmInput, tau: &mut [f64]) -> ArmOutput {
        // The shapes are fixed at construction (6 x nj), so this cannot fail; a zero
        // torque is the safe answer if it ever did.
        match self
            .controller
            .update_with_torque(input, &self.data.jm, tau)
        {
            Ok(out) => out,
            Err(_) => {
                tau.fill(0.0);
                self.controller.update(input)
            }
        }
    }
}
