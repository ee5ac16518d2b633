//! The hardware emulator: plays the robot on the far side of the bridge's UDP link, with the
//! plant's dynamics and a clock of its own. The loops are the `robot_emulator` crate's.

fn main() -> anyhow::Result<()> {
    robot_emulator::emulator_main()
}
