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
/// node before it in the period (plant -> arm -> base -> passivity -> plant).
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
