//! The hardware emulator: plays the robot on the far side of the bridge's UDP link, with the
//! plant's dynamics and a clock of its own. The loops are the `robot_emulator` crate's.

fn main() -> std::process::ExitCode {
    runtime::usage::node_exit("emulator_node", robot_emulator::emulator_main())
}
