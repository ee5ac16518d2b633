//! The base controller node: every `T_b`, the base wrench of eq. (16), held by its receivers.

fn main() -> anyhow::Result<()> {
    launcher::controller_main::controller_main(
        schedule::NodeId::Base,
        launcher::base_ports::BasePorts::open,
    )
}
