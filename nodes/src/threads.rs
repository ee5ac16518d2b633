//! The nodes as threads of one process over the in-process transport, with the runners and
//! ports the node processes use: what the tests beside the runners and the bridge run to show
//! that a run through the ports records what `launcher sim` records, without processes or
//! shared memory.

use anyhow::{Context, Result};
use runtime::controller_ports::ControllerPorts;
use runtime::lockstep_runner::run_lockstep;
use runtime::node::{Mode, NodeArgs, NodeShell, Trigger};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Barrier};
use transport::{LoopStats, MemoryBus};

/// A lock-step node's shell for the paper scenario's first `duration_s`, with `impair` on
/// top, writing to `out`; `stop` ends its loop.
pub fn shell(
    out: &Path,
    stop: &Arc<AtomicBool>,
    impair: &[&str],
    duration_s: f64,
) -> Result<NodeShell> {
    let scenario =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity.toml");
    let overrides = scenario::Overrides {
        impair: impair.iter().map(|s| s.to_string()).collect(),
        duration_s: Some(duration_s),
    };
    Ok(NodeShell {
        args: NodeArgs {
            scenario: scenario.clone(),
            mode: Mode::Lockstep,
            prefix: "unused_".into(),
            out: out.to_path_buf(),
            impair: vec![],
            trigger: Trigger::State,
            cpu: None,
            duration: None,
            pace: None,
            live: None,
            live_wait: None,
        },
        setup: scenario::Setup::load_with_overrides(&scenario, &overrides)?,
        stop: stop.clone(),
        signals: false,
    })
}

/// A controller's lock-step runner on its own thread: its ports opened, then `start` waited
/// for (so that every subscriber exists before the plant publishes). The thread's result is
/// the runner's.
pub fn controller<P: ControllerPorts + Send + 'static>(
    shell: NodeShell,
    bus: MemoryBus,
    start: Arc<Barrier>,
    open: fn(&NodeShell, &MemoryBus) -> Result<P>,
) -> std::thread::JoinHandle<Result<()>> {
    std::thread::spawn(move || {
        // The barrier counts every thread: wait on it even when the ports fail to open.
        let ports = open(&shell, &bus);
        start.wait();
        let mut ports = ports?;
        let mut stats = LoopStats::new(ports.id().name())?;
        run_lockstep(&shell, &bus, &mut ports, &mut stats)
    })
}

/// The three controllers as threads; `start` must count them and the caller.
pub fn controllers(
    make: impl Fn() -> Result<NodeShell>,
    bus: &MemoryBus,
    start: &Arc<Barrier>,
) -> Result<[std::thread::JoinHandle<Result<()>>; 3]> {
    Ok([
        controller(
            make()?,
            bus.clone(),
            start.clone(),
            crate::arm_ports::ArmPorts::open,
        ),
        controller(
            make()?,
            bus.clone(),
            start.clone(),
            crate::base_ports::BasePorts::open,
        ),
        controller(
            make()?,
            bus.clone(),
            start.clone(),
            crate::observer_ports::ObserverPorts::open,
        ),
    ])
}

/// `launcher sim`'s recording of `shell`'s scenario, written to `out`.
pub fn sim_recording(shell: &NodeShell, out: &Path) -> Result<Vec<u8>> {
    let mut files = sim::RunFiles::create(out, &shell.setup)?;
    sim::run(&shell.setup, |t| files.add(t)).map_err(|e| anyhow::anyhow!("{e}"))?;
    drop(files);
    let csv = out.join("recording.csv");
    std::fs::read(&csv).with_context(|| format!("{}", csv.display()))
}
