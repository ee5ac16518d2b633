//! The lock-step runner: a controller sleeps on its wake-up event, runs its period, and hands
//! over to whom the schedule names ([`schedule::PeriodPlan::wakes`]); the plant drives
//! virtual time. Same schedule and the same unit functions as `launcher sim`: the same numbers.

use crate::controller_ports::ControllerPorts;
use crate::node::{NodeShell, POLL};
use anyhow::Result;
use schedule::NodeId;
use transport::{Listen, LoopStats, Notify, Transport, deadline};

/// Runs `node` until the stop flag rises.
pub fn run_lockstep<B: Transport>(
    shell: &NodeShell,
    bus: &B,
    node: &mut impl ControllerPorts,
    stats: &mut LoopStats,
) -> Result<()> {
    let id = node.id();
    shell.pin_lockstep(id.name());
    let schedule = shell.setup.schedule();
    let wake = bus.listener(id)?;
    // A notifier for every unit it hands over to in some period.
    let mut to: [Option<B::Notifier>; NodeId::ALL.len()] = Default::default();
    for (slot, target) in to.iter_mut().zip(NodeId::ALL) {
        if schedule.may_wake(id, target) {
            *slot = Some(bus.notifier(target)?);
        }
    }
    shell.ready(id.name());
    while !shell.stopped() {
        if !wake.wait(POLL)? {
            continue;
        }
        let t0 = deadline::now_ns();
        let done = node.period(None, &schedule)?;
        stats.work(t0, deadline::now_ns());
        for target in schedule.plan(done.tick).wakes(id) {
            let Some(n) = &to[target as usize] else {
                continue;
            };
            // The plant tells its answers apart by the event id.
            match target {
                NodeId::Plant => n.notify_id(id.answer_id())?,
                _ => n.notify()?,
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::test_nodes::{controllers, shell, sim_recording};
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
        let a = sim_recording(&shell(&sim_out, &stop, impair, 1.2), &sim_out);
        let bus = MemoryBus::new();
        let start = Arc::new(Barrier::new(4));
        let nodes = controllers(|| shell(&run_out, &stop, impair, 1.2), &bus, &start);
        start.wait();
        crate::plant_runner::run_plant(&shell(&run_out, &stop, impair, 1.2), &bus).unwrap();
        stop.store(true, Ordering::Relaxed);
        for n in nodes {
            n.join().unwrap();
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
}
