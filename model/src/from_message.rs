use crate::Configuration;
use messages::PlantState;
use nalgebra::DVector;

/// The configuration and generalized velocity of a state message, in the model's conventions
/// (`conventions`: `nu = [v_b; omega_b; dq]`, base velocities in world): the one conversion
/// every reader of a state uses (the arm controller, the bridge and its predictor, the
/// recorder). No allocation; `cfg` and `nu` are sized for the message's [`messages::ARM_DOF`]
/// joints.
pub fn state_from_message(m: &PlantState, cfg: &mut Configuration, nu: &mut DVector<f64>) {
    cfg.base_pos = m.base_pos.into();
    cfg.base_quat = m.base_orientation();
    cfg.q.copy_from_slice(&m.q);
    nu.fixed_rows_mut::<6>(0).copy_from_slice(&m.base_twist());
    nu.rows_mut(6, m.dq.len()).copy_from_slice(&m.dq);
}
