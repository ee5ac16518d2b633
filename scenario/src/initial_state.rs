//! The plant's state at `t = 0` from `[initial]`: base pose and twist, joint angles and rates
//! (frames of [`model::conventions`]: base position of its centre of mass and base twist
//! `[v; omega]` in world, orientation from roll, pitch, yaw about fixed world x, y, z).

use crate::Initial;
use model::Model;
use nalgebra::{DVector, UnitQuaternion, Vector3};
use plant::RobotState;

/// The state `(q, nu)` of eq. (1) that `ini` describes, for `model`.
pub(crate) fn initial_state(model: &Model, ini: &Initial) -> RobotState {
    let mut initial = RobotState::rest(model);
    initial.cfg.base_pos = Vector3::from(ini.base_pos_m);
    let [roll, pitch, yaw] = ini.base_rpy_rad;
    initial.cfg.base_quat = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
    initial.cfg.q = DVector::from_column_slice(&ini.q_rad);
    initial
        .nu
        .fixed_rows_mut::<3>(0)
        .copy_from_slice(&ini.base_vel_mps);
    initial
        .nu
        .fixed_rows_mut::<3>(3)
        .copy_from_slice(&ini.base_omega_radps);
    // Lengths checked by the loader (`robot::check_joint_counts`); empty rates are zero.
    if !ini.dq_radps.is_empty() {
        initial
            .nu
            .rows_mut(6, ini.dq_radps.len())
            .copy_from_slice(&ini.dq_radps);
    }
    initial
}
