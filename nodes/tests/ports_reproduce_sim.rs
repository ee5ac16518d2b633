//! The three controllers' ports, outside any runner, period by period against `launcher sim`.
#![allow(clippy::unwrap_used)]

use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use nodes::arm_ports::ArmPorts;
use nodes::base_ports::BasePorts;
use nodes::observer_ports::ObserverPorts;
use runtime::controller_ports::ControllerPorts;
use schedule::NodeId;
use transport::{Drain, MemoryBus, Publish, Transport};

/// The three controllers' ports over the in-process transport, woken in the schedule's
/// order with the states `launcher sim` recorded: each period's outputs must be the
/// simulation's, bit for bit. No process, no shared memory: what the lock-step runner does
/// between its wake-ups.
fn ports_reproduce_the_simulation(impair: &[&str]) {
    // 1.2 s: three base updates (periods 0, 500, 1000).
    let stop = Default::default();
    let shell = nodes::threads::shell(std::path::Path::new("unused"), &stop, impair, 1.2).unwrap();
    let mut ticks = vec![];
    sim::run(&shell.setup, |t| {
        ticks.push(*t);
        Ok::<_, ()>(())
    })
    .unwrap();
    let bus = MemoryBus::new();
    let state_out = bus.publisher::<PlantState>().unwrap();
    let arm_in = bus.subscriber_buffered::<ArmCommand>(1).unwrap();
    let base_in = bus.subscriber_buffered::<BaseCommand>(1).unwrap();
    let pc_in = bus.subscriber_buffered::<PcCommand>(1).unwrap();
    let mut arm = ArmPorts::open(&shell, &bus).unwrap();
    let mut base = BasePorts::open(&shell, &bus).unwrap();
    let mut pc = ObserverPorts::open(&shell, &bus).unwrap();
    let schedule = shell.setup.schedule();
    let (mut a, mut b, mut p) = Default::default();
    for t in &ticks {
        let k = t.state.tick;
        state_out.send(&t.state).unwrap();
        for unit in schedule.plan(k).order() {
            let done = match unit {
                NodeId::Arm => arm.period(None, &schedule),
                NodeId::Base => base.period(None, &schedule),
                NodeId::Passivity => pc.period(None, &schedule),
                NodeId::Plant => unreachable!(),
            }
            .unwrap();
            assert_eq!(done.tick, k);
        }
        arm_in.drain(|c| a = c).unwrap();
        base_in.drain(|c| b = c).unwrap();
        pc_in.drain(|c| p = c).unwrap();
        assert_eq!((a, b, p), (t.arm, t.base, t.pc), "period {k} ({impair:?})");
    }
    assert_eq!(ticks.len(), 1200);
    assert_ne!(b, BaseCommand::default(), "the base controller ran");
}

#[test]
fn the_controllers_ports_compute_what_the_simulation_computes() {
    ports_reproduce_the_simulation(&[]);
}

#[test]
fn through_impaired_channels_too() {
    ports_reproduce_the_simulation(&["all:delay_s=0.003", "base:drop_probability=0.2"]);
}
