//! The plant node: integrates the robot every `T_m` under the commands it holds, publishes its
//! state, watches its inputs, and records the run (the same files as `launcher sim`). The loops
//! are the launcher library's ([`launcher::plant_runner`]).

fn main() -> anyhow::Result<()> {
    launcher::plant_runner::plant_main()
}
