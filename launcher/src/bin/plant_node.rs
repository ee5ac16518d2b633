//! The plant node: integrates the robot every `T_m` under the commands it holds, publishes its
//! state, watches its inputs, and records the run (the same files as `launcher sim`). The loops
//! are the runtime's (`runtime::plant_runner`).

fn main() -> std::process::ExitCode {
    runtime::usage::node_exit("plant_node", runtime::plant_runner::plant_main())
}
