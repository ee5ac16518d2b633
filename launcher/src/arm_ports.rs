//! The arm controller's ports: plant state in, joint torques out, every `T_m` (eqs. 2, 7, 15).

use crate::controller_ports::{ControllerPorts, PeriodDone};
use crate::node::{NodeShell, Staleness};
use anyhow::Result;
use arm_ctrl::ArmUnit;
use impairment::ImpairedChannel;
use messages::{ArmCommand, PlantState};
use scenario::Channel;
use schedule::NodeId;
use transport::{Bus, Publisher, Subscriber, deadline};

pub struct ArmPorts {
    state_in: Subscriber<PlantState>,
    out: Publisher<ArmCommand>,
    unit: ArmUnit,
    state: ImpairedChannel<PlantState>,
    stale: Staleness,
    /// The newest period the plant has published (the tick this node's output belongs to).
    tick: u64,
}

impl ArmPorts {
    pub fn open(shell: &NodeShell, bus: &Bus) -> Result<Self> {
        let setup = &shell.setup;
        Ok(Self {
            state_in: shell.subscriber(bus, Channel::StateToArm, 1)?,
            out: bus.publisher()?,
            unit: setup.arm_unit(),
            state: setup.channel(Channel::StateToArm, shell.clock()),
            stale: Staleness::new("plant/state", setup.file.watchdog.stale_periods.into()),
            tick: 0,
        })
    }
}

impl ControllerPorts for ArmPorts {
    fn id(&self) -> NodeId {
        NodeId::Arm
    }

    fn period(&mut self, wall_ns: Option<u64>, _: &schedule::Schedule) -> Result<PeriodDone> {
        let (tick, state) = (&mut self.tick, &mut self.state);
        let mut stamp = None;
        self.state_in.drain(|s| {
            *tick = s.tick;
            stamp = Some(s.stamp_ns);
            state.offer(s);
        })?;
        // Only the newest delivered state is answered; the plant holds the rest.
        let fresh = self.state.poll(wall_ns.unwrap_or(self.tick));
        if let Some(s) = fresh {
            let mut cmd = self.unit.step(&s);
            cmd.tick = self.tick;
            cmd.stamp_ns = wall_ns.map_or(0, |_| deadline::now_ns());
            self.out.send(&cmd)?;
        }
        self.stale.period(fresh.is_some(), "arm_ctrl");
        Ok(PeriodDone {
            tick: self.tick,
            answered: fresh.map(|s| s.tick),
            state_stamp: stamp,
        })
    }

    fn quiet_period(&mut self) {
        self.stale.period(false, "arm_ctrl");
    }

    fn report(&self, stats: &transport::LoopStats) -> serde_json::Value {
        crate::node::report(
            stats,
            &[(Channel::StateToArm, self.state.counts)],
            &[&self.stale],
        )
    }
}
