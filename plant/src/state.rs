use model::{Configuration, Model};
use nalgebra::DVector;

/// The plant's state `(x, nu)`: configuration and generalized velocity
/// (`[v_b; omega_b; dq]`, world frame, see [`model::conventions`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RobotState {
    pub cfg: Configuration,
    pub nu: DVector<f64>,
}

impl RobotState {
    /// At rest in the neutral configuration.
    pub fn rest(model: &Model) -> Self {
        Self {
            cfg: Configuration::neutral(model),
            nu: DVector::zeros(model.nv()),
        }
    }

    /// Copies `other` into `self` without allocating.
    pub fn copy_from(&mut self, other: &RobotState) {
        self.cfg.base_pos = other.cfg.base_pos;
        self.cfg.base_quat = other.cfg.base_quat;
        self.cfg.q.copy_from(&other.cfg.q);
        self.nu.copy_from(&other.nu);
    }

    /// Takes the configuration and velocity of state message `m`, without allocating (for a
    /// node that knows the robot only by its messages: the bridge, its predictor).
    pub fn set_from_message(&mut self, m: &messages::PlantState) {
        model::state_from_message(m, &mut self.cfg, &mut self.nu);
    }
}
