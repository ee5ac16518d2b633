//! The passivity observer and controller node, every `T_m` (eqs. 19-21).

fn main() -> std::process::ExitCode {
    runtime::usage::node_exit("passivity_node", nodes::passivity_main())
}
