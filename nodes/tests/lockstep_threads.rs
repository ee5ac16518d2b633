//! The four nodes as threads over the in-process transport, with the lock-step runners.
#![allow(clippy::unwrap_used)]

use nodes::threads::{controllers, shell, sim_recording};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Barrier};
use transport::MemoryBus;

/// The four nodes as threads of this process over the in-process transport, the runners
/// and ports the node processes use: the plant's recording is `launcher sim`'s, byte for
/// byte. What the multi-process test shows with iceoryx2, here without processes.
fn threads_record_what_the_simulation_records(impair: &[&str], name: &str) {
    let dir = std::env::temp_dir().join(format!("lockstep_{name}_{}", std::process::id()));
    let (sim_out, run_out) = (dir.join("sim"), dir.join("run"));
    let stop = Arc::new(AtomicBool::new(false));
    let a = sim_recording(&shell(&sim_out, &stop, impair, 1.2).unwrap(), &sim_out).unwrap();
    let bus = MemoryBus::new();
    let start = Arc::new(Barrier::new(4));
    let nodes = controllers(|| shell(&run_out, &stop, impair, 1.2), &bus, &start).unwrap();
    start.wait();
    runtime::plant_runner::run_plant(&shell(&run_out, &stop, impair, 1.2).unwrap(), &bus).unwrap();
    stop.store(true, Ordering::Relaxed);
    for n in nodes {
        n.join().unwrap().unwrap();
    }
    let b = std::fs::read(run_out.join("recording.csv")).unwrap();
    assert!(a.len() > 100_000, "{} bytes", a.len());
    assert!(
        a == b,
        "the threads' recording differs from the simulation's ({impair:?})"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn four_threads_over_the_memory_bus_record_what_launcher_sim_records() {
    threads_record_what_the_simulation_records(&[], "plain");
}

#[test]
fn and_through_impaired_channels() {
    threads_record_what_the_simulation_records(
        &["all:delay_s=0.003", "base:drop_probability=0.2"],
        "impaired",
    );
}
