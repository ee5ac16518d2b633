//! The base controller's ports: every `T_b`, the base wrench of eq. (16), held by its receivers.

use anyhow::Result;
use base_ctrl::BaseUnit;
use impairment::ImpairedChannel;
use messages::{ArmCommand, BaseCommand, PcCommand};
use runtime::controller_ports::{ControllerPorts, PeriodDone};
use runtime::node::NodeShell;
use runtime::state_input::StateInput;
use scenario::Channel;
use schedule::NodeId;
use transport::{Bus, Drain, Publish, Transport, deadline};

pub struct BasePorts<B: Transport = Bus> {
    /// Its own period is `T_b`: stale after `base_stale_periods` `T_b` without a fresh state.
    state: StateInput<B>,
    arm_in: B::Subscriber<ArmCommand>,
    pc_in: B::Subscriber<PcCommand>,
    arm: ImpairedChannel<ArmCommand>,
    pc: ImpairedChannel<PcCommand>,
    out: B::Publisher<BaseCommand>,
    unit: BaseUnit,
}

impl<B: Transport> BasePorts<B> {
    pub fn open(shell: &NodeShell, bus: &B) -> Result<Self> {
        let setup = &shell.setup;
        let clock = shell.clock();
        // Read once per T_b: the queues hold every message of a period T_b.
        let n = u64::from(setup.ratio());
        let stale = setup.watchdog().base_stale_periods.into();
        let input = (Channel::StateToBase, NodeId::Base);
        Ok(Self {
            state: StateInput::open(shell, bus, input, n, stale)?,
            arm_in: shell.subscriber(bus, Channel::ArmToBase, n)?,
            pc_in: shell.subscriber(bus, Channel::PcToBase, n)?,
            arm: setup.channel_polled_every(Channel::ArmToBase, clock, n),
            pc: setup.channel_polled_every(Channel::PcToBase, clock, n),
            out: bus.publisher()?,
            unit: setup.base_unit(),
        })
    }
}

impl<B: Transport> ControllerPorts for BasePorts<B> {
    fn id(&self) -> NodeId {
        NodeId::Base
    }

    /// Lock-step (`wall_ns` `None`): the scheduled form, an update where the plan has one.
    /// Real time: the free-running form, its own `T_b` deadline decides, receivers hold.
    fn period(
        &mut self,
        wall_ns: Option<u64>,
        schedule: &schedule::Schedule,
    ) -> Result<PeriodDone> {
        let stamp = self.state.drain()?;
        let (arm, pc) = (&mut self.arm, &mut self.pc);
        self.arm_in.drain(|a| arm.offer(a))?;
        self.pc_in.drain(|p| pc.offer(p))?;
        let now = self.state.now(wall_ns);
        self.arm.poll(now);
        self.pc.poll(now);
        let fresh = self.state.poll(now);
        self.state.period(fresh.is_some());
        let k = self.state.tick();
        let due = wall_ns.is_some() || schedule.plan(k).computes(NodeId::Base);
        let mut answered = None;
        if due && let Some(s) = self.state.held() {
            let a = self.arm.held().unwrap_or_default();
            let p = self.pc.held().unwrap_or_default();
            let mut cmd = match wall_ns {
                None => self.unit.step(k, &s, &a, &p),
                Some(_) => self.unit.update(&s, &a, &p),
            };
            cmd.tick = k;
            cmd.stamp_ns = wall_ns.map_or(0, |_| deadline::now_ns());
            self.out.send(&cmd)?;
            answered = Some(s.tick);
        }
        Ok(PeriodDone {
            tick: k,
            answered,
            state_stamp: stamp,
        })
    }

    fn quiet_period(&mut self) {
        self.state.period(false);
    }

    fn report(&self, stats: &transport::LoopStats) -> serde_json::Value {
        let channels = [
            self.state.counts(Channel::StateToBase),
            (Channel::ArmToBase, self.arm.counts),
            (Channel::PcToBase, self.pc.counts),
        ];
        runtime::node::report(stats, &channels, &[self.state.staleness()])
    }
}
