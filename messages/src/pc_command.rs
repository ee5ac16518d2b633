/// The passivity observer and controller's output for one `T_m` period (eqs. 19-21).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PcCommand {
    pub tick: u64,
    pub state_tick: u64,
    pub stamp_ns: u64,
    /// PC wrench `F_pc = -beta xdot_b` (eq. 21), per dof.
    pub f_pc: [f64; 6],
    /// Observed energy `E_obs` per dof (eq. 19), J; energy absorbed by the port positive.
    pub e_obs: [f64; 6],
    /// Variable damping `beta` per dof (eq. 20).
    pub beta: [f64; 6],
}

crate::zero_copy_send!(PcCommand {
    tick,
    state_tick,
    stamp_ns,
    f_pc,
    e_obs,
    beta
});
