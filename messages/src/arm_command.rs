/// The arm controller's output for one `T_m` period.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArmCommand {
    pub tick: u64,
    pub state_tick: u64,
    pub stamp_ns: u64,
    /// State message's stamp, echoed so the plant can measure state-to-torque latency.
    pub state_stamp_ns: u64,
    /// Joints this command drives, `1..=MAX_JOINTS`: `tau[..n_joints]`, the rest zero.
    pub n_joints: u64,
    /// Joint torques `tau = J_m^T F_m` (eq. 7), N m.
    pub tau: [f64; super::MAX_JOINTS],
    /// Cartesian control wrench `F_m` (eq. 8/15) at the end effector, world.
    pub f_m: [f64; 6],
    /// End-effector position in world (m): the base controller needs it for `J_b` (eq. 9).
    pub ee_pos: [f64; 3],
}

crate::zero_copy_send!(ArmCommand {
    tick,
    state_tick,
    stamp_ns,
    state_stamp_ns,
    n_joints,
    tau,
    f_m,
    ee_pos
});

impl ArmCommand {
    /// The joint count, clamped to the capacity.
    pub fn joints(&self) -> usize {
        super::joint_count(self.n_joints)
    }

    /// The robot's joint torques, `tau[..n_joints]` (N m).
    pub fn joint_tau(&self) -> &[f64] {
        &self.tau[..self.joints()]
    }
}
