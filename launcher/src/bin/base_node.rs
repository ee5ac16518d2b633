//! The base controller node: every `T_b`, the base wrench of eq. (16), held by its receivers.

fn main() -> std::process::ExitCode {
    runtime::usage::node_exit("base_node", nodes::base_main())
}
