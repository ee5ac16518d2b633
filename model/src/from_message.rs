use crate::Configuration;
use messages::PlantState;
use nalgebra::DVector;

/// The configuration and generalized velocity of a state message, in the model's conventions
/// (`conventions`: `nu = [v_b; omega_b; dq]`, base velocities in world): the one conversion
/// every reader of a state uses (the arm controller, the bridge and its predictor, the
/// recorder). No allocation. The model's joint count (`cfg.q.len()`) decides how many entries
/// are read: the message's `n_joints` is checked once, where the run starts (the scenario
/// loader, the bridge's decoder), not per period; entries past the message's capacity are zero.
pub fn state_from_message(m: &PlantState, cfg: &mut Configuration, nu: &mut DVector<f64>) {
    let nj = cfg.q.len().min(messages::MAX_JOINTS);
    cfg.base_pos = m.base_pos.into();
    cfg.base_quat = m.base_orientation();
    cfg.q.rows_mut(0, nj).copy_from_slice(&m.q[..nj]);
    nu.fixed_rows_mut::<6>(0).copy_from_slice(&m.base_twist());
    nu.rows_mut(6, nj).copy_from_slice(&m.dq[..nj]);
}
