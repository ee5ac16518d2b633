//! The whole of a controller node's `main`: start, ports, the runner of the mode, the report.

use crate::controller_ports::ControllerPorts;
use crate::node::{Mode, NodeShell};
use anyhow::Result;
use schedule::NodeId;
use transport::{Bus, LoopStats, Transport};

/// Runs controller `id`, its ports built by `ports` once the scenario is loaded and the bus is
/// open; prints the `timing` line the launcher collects.
pub fn controller_main<P: ControllerPorts>(
    id: NodeId,
    ports: impl FnOnce(&NodeShell, &Bus) -> Result<P>,
) -> Result<()> {
    let shell = NodeShell::start(id.name())?;
    let span = tracing::info_span!("node", node = id.name());
    let _g = span.enter();
    let bus = Bus::open(id.name(), &shell.args.prefix)?;
    let node = ports(&shell, &bus)?;
    let report = run_controller(&shell, &bus, node)?;
    crate::machine_line::emit(format_args!("timing {report}"));
    Ok(())
}

/// The loop of a controller whose ports are open, over any transport, in the shell's mode;
/// its closing report.
pub fn run_controller<B: Transport, P: ControllerPorts>(
    shell: &NodeShell,
    bus: &B,
    mut node: P,
) -> Result<serde_json::Value> {
    let mut stats = LoopStats::new(node.id().name())?;
    match shell.args.mode {
        Mode::Lockstep => crate::lockstep_runner::run_lockstep(shell, bus, &mut node, &mut stats)?,
        Mode::Realtime => crate::realtime_runner::run_realtime(shell, bus, &mut node, &mut stats)?,
    }
    Ok(node.report(&stats))
}
