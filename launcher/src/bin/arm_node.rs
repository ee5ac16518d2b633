//! The arm controller node: plant state in, joint torques out, every `T_m` (eqs. 2, 7, 15).

fn main() -> std::process::ExitCode {
    runtime::usage::node_exit("arm_node", nodes::arm_main())
}
