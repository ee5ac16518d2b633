//! The gateway node: on the plant's host, the base controller's stand-in for a base controller
//! on another computer, over Zenoh (`launcher::gateway`).

use clap::Parser;

fn main() -> anyhow::Result<()> {
    launcher::gateway::gateway_main(launcher::gateway::GatewayArgs::parse())
}
