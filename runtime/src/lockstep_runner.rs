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
