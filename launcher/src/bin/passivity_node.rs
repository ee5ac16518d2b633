//! The passivity observer and controller node, every `T_m` (eqs. 19-21).

fn main() -> anyhow::Result<()> {
    launcher::controller_main::controller_main(
        schedule::NodeId::Passivity,
        launcher::observer_ports::ObserverPorts::open,
    )
}
