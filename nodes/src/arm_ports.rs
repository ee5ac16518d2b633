//! The arm controller's ports: plant state in, joint torques out, every `T_m` (eqs. 2, 7, 15).

use anyhow::Result;
use arm_ctrl::ArmUnit;
use messages::ArmCommand;
use runtime::controller_ports::{ControllerPorts, PeriodDone};
use runtime::node::NodeShell;
use runtime::state_input::StateInput;
use scenario::Channel;
use schedule::NodeId;
use transport::{Bus, Publish, Transport, deadline};

pub struct ArmPorts<B: Transport = Bus> {
    state: StateInput<B>,
    out: B::Publisher<ArmCommand>,
    unit: ArmUnit,
}

impl<B: Transport> ArmPorts<B> {
    pub fn open(shell: &NodeShell, bus: &B) -> Result<Self> {
        let stale = shell.setup.watchdog().stale_periods.into();
        Ok(Self {
            state: StateInput::open(shell, bus, (Channel::StateToArm, NodeId::Arm), 1, stale)?,
            out: bus.publisher()?,
            unit: shell.setup.arm_unit(),
        })
    }
}

impl<B: Transport> ControllerPorts for ArmPorts<B> {
    fn id(&self) -> NodeId {
        NodeId::Arm
    }

    fn period(&mut self, wall_ns: Option<u64>, _: &schedule::Schedule) -> Result<PeriodDone> {
        let stamp = self.state.drain()?;
        // Only the newest delivered state is answered; the plant holds the rest.
        let fresh = self.state.poll(self.state.now(wall_ns));
        if let Some(s) = fresh {
            let mut cmd = self.unit.step(&s);
            cmd.tick = self.state.tick();
            cmd.stamp_ns = wall_ns.map_or(0, |_| deadline::now_ns());
            self.out.send(&cmd)?;
        }
        Ok(self.state.answered(fresh, stamp))
    }

    fn quiet_period(&mut self) {
        self.state.period(false);
    }

    fn report(&self, stats: &transport::LoopStats) -> serde_json::Value {
        let channels = [self.state.counts(Channel::StateToArm)];
        runtime::node::report(stats, &channels, &[self.state.staleness()])
    }
}
