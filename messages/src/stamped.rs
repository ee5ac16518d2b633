/// When and in which period a message was sent: what a channel impairment needs to delay, drop
/// or hold it (the `impairment` crate). Every message's `tick` is the fast period `T_m` in which
/// it was published and `stamp_ns` the publisher's monotonic clock at that moment (0 on
/// virtual time).
pub trait Stamped: Copy {
    fn sent_tick(&self) -> u64;
    fn sent_ns(&self) -> u64;
}

macro_rules! stamped {
    ($($t:ty),*) => {$(
        impl Stamped for $t {
            fn sent_tick(&self) -> u64 {
                self.tick
            }
            fn sent_ns(&self) -> u64 {
                self.stamp_ns
            }
        }
    )*};
}

stamped!(
    crate::PlantState,
    crate::ArmCommand,
    crate::BaseCommand,
    crate::PcCommand
);
