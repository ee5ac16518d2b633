use iceoryx2::prelude::ZeroCopySend;
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState, Supervision};

/// A message type and the topic it travels on (`<run>/<NAME>`).
pub trait Topic: ZeroCopySend + std::fmt::Debug + Copy + Default + Send + Sync + 'static {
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
