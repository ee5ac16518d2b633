//! For unit tests: nodes as threads of the test process over the in-process transport, with
//! the runners and ports the node processes use.

use crate::controller_ports::ControllerPorts;
use crate::lockstep_runner::run_lockstep;
use crate::node::{Mode, NodeArgs, NodeShell, Trigger};
use anyhow::Result;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Barrier};
use transport::{LoopStats, MemoryBus};

/// A lock-step node's shell for the paper scenario's first `duration_s`, with `impair` on
/// top, writing to `out`; `stop` ends its loop.
pub fn shell(out: &Path, stop: &Arc<AtomicBool>, impair: &[&str], duration_s: f64) -> NodeShell {
    let scenario =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity.toml");
    let overrides = scenario::Overrides {
        impair: impair.iter().map(|s| s.to_string()).collect(),
        duration_s: Some(duration_s),
    };
    NodeShell {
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
        },
        setup: scenario::Setup::load_with_overrides(&scenario, &overrides).unwrap(),
        stop: stop.clone(),
        signals: false,
    }
}

/// A controller's lock-step runner on its own thread: its ports opened, then `start` waited
/// for (so that every subscriber exists before the plant publishes).
pub fn controller<P: ControllerPorts + Send + 'static>(
    shell: NodeShell,
    bus: MemoryBus,
    start: Arc<Barrier>,
    open: fn(&NodeShell, &MemoryBus) -> Result<P>,
) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        let mut ports = open(&shell, &bus).unwrap();
        let mut stats = LoopStats::new(ports.id().name()).unwrap();
        start.wait();
        run_lockstep(&shell, &bus, &mut ports, &mut stats).unwrap();
    })
}

/// The three controllers as threads; `start` must count them and the caller.
pub fn controllers(
    make: impl Fn() -> NodeShell,
    bus: &MemoryBus,
    start: &Arc<Barrier>,
) -> [std::thread::JoinHandle<()>; 3] {
    [
        controller(
            make(),
            bus.clone(),
            start.clone(),
            crate::arm_ports::ArmPorts::open,
        ),
        controller(
            make(),
            bus.clone(),
            start.clone(),
            crate::base_ports::BasePorts::open,
        ),
        controller(
            make(),
            bus.clone(),
            start.clone(),
            crate::observer_ports::ObserverPorts::open,
        ),
    ]
}

/// `launcher sim`'s recording of `shell`'s scenario, written to `out`.
pub fn sim_recording(shell: &NodeShell, out: &Path) -> Vec<u8> {
    let mut files = sim::RunFiles::create(out, &shell.setup).unwrap();
    sim::run(&shell.setup, |t| files.add(t)).unwrap();
    drop(files);
    std::fs::read(out.join("recording.csv")).unwrap()
}
