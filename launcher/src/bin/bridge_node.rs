//! The bridge node: takes the plant's place on the bus and talks to the robot over UDP. The
//! loops are the `bridge_runner` crate's.

fn main() -> std::process::ExitCode {
    runtime::usage::node_exit("bridge_node", bridge_runner::bridge_main())
}
