//! The hardware emulator: plays the robot on the far side of the bridge's UDP link, with the
//! plant's dynamics and a clock of its own. The loops are the launcher library's
//! ([`launcher::emulator_runner`]).

fn main() -> anyhow::Result<()> {
    launcher::emulator_runner::emulator_main()
}
