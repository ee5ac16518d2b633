/// The launcher's word to the plant: which nodes it saw die. The plant puts the inputs those
/// nodes fed into the safe state at its next period, without waiting for them to go stale
/// (a 2 Hz base controller would take seconds to look stale).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Supervision {
    /// Bit per node: [`Supervision::ARM`], [`Supervision::BASE`], [`Supervision::PASSIVITY`].
    pub dead: u32,
    /// Monotonic clock of the launcher when it saw the (last) death (ns).
    pub stamp_ns: u64,
}

crate::zero_copy_send!(Supervision { dead, stamp_ns });

impl Supervision {
    pub const ARM: u32 = 1;
    pub const BASE: u32 = 2;
    pub const PASSIVITY: u32 = 4;
}
