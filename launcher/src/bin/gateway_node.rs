//! The gateway node: on the plant's host, the base controller's stand-in for a base controller
//! on another computer, over Zenoh (`nodes::gateway`).

use clap::Parser;

fn main() -> std::process::ExitCode {
    runtime::usage::node_exit(
        "gateway_node",
        nodes::gateway::gateway_main(nodes::gateway::GatewayArgs::parse()),
    )
}
