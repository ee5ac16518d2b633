//! The passivity observer's and controller's ports, every `T_m` (eqs. 19-21).

use anyhow::Result;
use impairment::ImpairedChannel;
use messages::{BaseCommand, PcCommand};
use passivity::PassivityUnit;
use runtime::controller_ports::{ControllerPorts, PeriodDone};
use runtime::node::NodeShell;
use runtime::state_input::StateInput;
use scenario::Channel;
use schedule::NodeId;
use transport::{Bus, Drain, Publish, Transport, deadline};

pub struct ObserverPorts<B: Transport = Bus> {
    state: StateInput<B>,
    base_in: B::Subscriber<BaseCommand>,
    base: ImpairedChannel<BaseCommand>,
    out: B::Publisher<PcCommand>,
    unit: PassivityUnit,
    /// The unit's error has been logged (once; the plant holds the last command).
    warned: bool,
}

impl<B: Transport> ObserverPorts<B> {
    pub fn open(shell: &NodeShell, bus: &B) -> Result<Self> {
        let setup = &shell.setup;
        let stale = setup.watchdog().stale_periods.into();
        let input = (Channel::StateToPassivity, NodeId::Passivity);
        Ok(Self {
            state: StateInput::open(shell, bus, input, 1, stale)?,
            base_in: shell.subscriber(bus, Channel::BaseToPassivity, 1)?,
            base: setup.channel(Channel::BaseToPassivity, shell.clock()),
            out: bus.publisher()?,
            unit: setup.passivity_unit(),
            warned: false,
        })
    }
}

impl<B: Transport> ControllerPorts for ObserverPorts<B> {
    fn id(&self) -> NodeId {
        NodeId::Passivity
    }

    fn period(&mut self, wall_ns: Option<u64>, _: &schedule::Schedule) -> Result<PeriodDone> {
        let stamp = self.state.drain()?;
        let base = &mut self.base;
        self.base_in.drain(|b| base.offer(b))?;
        let now = self.state.now(wall_ns);
        self.base.poll(now);
        let fresh = self.state.poll(now);
        if let Some(s) = fresh {
            match self.unit.step(&s, &self.base.held().unwrap_or_default()) {
                Ok(mut cmd) => {
                    cmd.tick = self.state.tick();
                    cmd.stamp_ns = wall_ns.map_or(0, |_| deadline::now_ns());
                    self.out.send(&cmd)?;
                }
                Err(e) if !self.warned => {
                    self.warned = true;
                    tracing::error!("{e}; the plant holds the last command");
                }
                Err(_) => {}
            }
        }
        Ok(self.state.answered(fresh, stamp))
    }

    fn quiet_period(&mut self) {
        self.state.period(false);
    }

    fn report(&self, stats: &transport::LoopStats) -> serde_json::Value {
        let channels = [
            self.state.counts(Channel::StateToPassivity),
            (Channel::BaseToPassivity, self.base.counts),
        ];
        runtime::node::report(stats, &channels, &[self.state.staleness()])
    }
}
