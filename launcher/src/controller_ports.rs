//! What a controller node is to its runner: a unit of the schedule with ports around it.
//!
//! The runners ([`crate::lockstep_runner`], [`crate::realtime_runner`]) own the loop, the
//! clock, the wake-ups and the loop statistics; a [`ControllerPorts`] owns the unit (a control
//! law of `arm_ctrl`, `base_ctrl` or `passivity`), its subscribers and publisher, the channel
//! impairments on its inputs and the staleness watch. The same unit functions run in
//! `launcher sim` (`sim::run`), so the three runners differ only in how time passes and how
//! messages travel.

use anyhow::Result;
use schedule::NodeId;

/// What one period of a controller took in and gave out, for its runner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PeriodDone {
    /// The newest plant period seen (the schedule's `k` in lock-step).
    pub tick: u64,
    /// The plant period of the fresh state this period answered, if one.
    pub answered: Option<u64>,
    /// The plant's stamp (ns) of the newest state taken in this period, if one came.
    pub state_stamp: Option<u64>,
}

/// A controller unit with its ports.
pub trait ControllerPorts {
    /// Which unit of the schedule it is.
    fn id(&self) -> NodeId;

    /// One period. `wall_ns`: now on the monotonic clock in real time; `None` on virtual time,
    /// where now is the newest plant period. Takes what arrived (through the channels'
    /// impairments), computes where the schedule says so, publishes.
    fn period(&mut self, wall_ns: Option<u64>, plan: &schedule::Schedule) -> Result<PeriodDone>;

    /// A period in which nothing woke it (real time, `--trigger state`): its inputs are one
    /// period older.
    fn quiet_period(&mut self);

    /// The node's closing report: what its input channels did and how often an input went
    /// stale, on top of the runner's loop timing.
    fn report(&self, stats: &transport::LoopStats) -> serde_json::Value;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm_ports::ArmPorts;
    use crate::base_ports::BasePorts;
    use crate::observer_ports::ObserverPorts;
    use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
    use transport::{Drain, MemoryBus, Publish, Transport};

    /// The three controllers' ports over the in-process transport, woken in the schedule's
    /// order with the states `launcher sim` recorded: each period's outputs must be the
    /// simulation's, bit for bit. No process, no shared memory: what the lock-step runner does
    /// between its wake-ups.
    fn ports_reproduce_the_simulation(impair: &[&str]) {
        // 1.2 s: three base updates (periods 0, 500, 1000).
        let stop = Default::default();
        let shell = crate::test_nodes::shell(std::path::Path::new("unused"), &stop, impair, 1.2);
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
}
