use iceoryx2::prelude::ZeroCopySend;
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState, Supervision};

/// A message type and the topic it travels on (`<run>/<NAME>`).
pub trait Topic: ZeroCopySend + std::fmt::Debug + Copy + Default + 'static {
    const NAME: &'static str;
}

impl Topic for PlantState {
    const NAME: &'static str = "plant/state";
}
impl Topic for ArmCommand {
    const NAME: &'static str = "arm_ctrl/command";
}
impl Topic for BaseCommand {
    const NAME: &'static str = "base_ctrl/command";
}
impl Topic for PcCommand {
    const NAME: &'static str = "passivity/command";
}
impl Topic for Supervision {
    const NAME: &'static str = "launcher/supervision";
}

/// The wake-up events of the lock-step schedule: each node sleeps on its own and is woken by the
/// node before it in the period. On the base controller's update periods the chain is
/// plant -> arm -> base -> passivity -> plant (each needs the one before); on the others the
/// plant wakes the arm and the observer at once (neither needs the other within a period) and
/// waits for both ([`PLANT_FROM_ARM`], [`PLANT_FROM_PASSIVITY`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wake {
    Plant,
    Arm,
    Base,
    Passivity,
}

impl Wake {
    pub fn name(self) -> &'static str {
        match self {
            Wake::Plant => "plant/wake",
            Wake::Arm => "arm_ctrl/wake",
            Wake::Base => "base_ctrl/wake",
            Wake::Passivity => "passivity/wake",
        }
    }
}

/// Event ids on the plant's wake-up, so that it can tell who has answered.
pub const PLANT_FROM_ARM: usize = 1;
pub const PLANT_FROM_PASSIVITY: usize = 2;
