/// The base controller's output, produced every `T_b` and held in between.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseCommand {
    pub tick: u64,
    pub state_tick: u64,
    pub stamp_ns: u64,
    /// `F_b` of eq. (16), without any passivity-controller term.
    pub f_b: [f64; 6],
    /// The passivity-controller wrench sampled at this update and added to `f_b` when the PC
    /// reaches the base at the base controller's rate (eq. 22 as printed); zero otherwise.
    pub f_pc: [f64; 6],
}

crate::zero_copy_send!(BaseCommand {
    tick,
    state_tick,
    stamp_ns,
    f_b,
    f_pc
});
