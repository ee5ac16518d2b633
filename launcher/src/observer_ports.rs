//! The passivity observer's and controller's ports, every `T_m` (eqs. 19-21).

use crate::controller_ports::{ControllerPorts, PeriodDone};
use crate::node::{NodeShell, Staleness};
use anyhow::Result;
use impairment::ImpairedChannel;
use messages::{BaseCommand, PcCommand, PlantState};
use passivity::PassivityUnit;
use scenario::Channel;
use schedule::NodeId;
use transport::{Bus, Publisher, Subscriber, deadline};

pub struct ObserverPorts {
    state_in: Subscriber<PlantState>,
    base_in: Subscriber<BaseCommand>,
    out: Publisher<PcCommand>,
    unit: PassivityUnit,
    state: ImpairedChannel<PlantState>,
    base: ImpairedChannel<BaseCommand>,
    stale: Staleness,
    /// The unit's error has been logged (once; the plant holds the last command).
    warned: bool,
    /// The newest period the plant has published.
    tick: u64,
}

impl ObserverPorts {
    pub fn open(shell: &NodeShell, bus: &Bus) -> Result<Self> {
        let setup = &shell.setup;
        let clock = shell.clock();
        Ok(Self {
            state_in: shell.subscriber(bus, Channel::StateToPassivity, 1)?,
            base_in: shell.subscriber(bus, Channel::BaseToPassivity, 1)?,
            out: bus.publisher()?,
            unit: setup.passivity_unit(),
            state: setup.channel(Channel::StateToPassivity, clock),
            base: setup.channel(Channel::BaseToPassivity, clock),
            stale: Staleness::new("plant/state", setup.file.watchdog.stale_periods.into()),
            warned: false,
            tick: 0,
        })
    }
}

impl ControllerPorts for ObserverPorts {
    fn id(&self) -> NodeId {
        NodeId::Passivity
    }

    fn period(&mut self, wall_ns: Option<u64>, _: &schedule::Schedule) -> Result<PeriodDone> {
        let (tick, state) = (&mut self.tick, &mut self.state);
        let mut stamp = None;
        self.state_in.drain(|s| {
            *tick = s.tick;
            stamp = Some(s.stamp_ns);
            state.offer(s);
        })?;
        let base = &mut self.base;
        self.base_in.drain(|b| base.offer(b))?;
        let now = wall_ns.unwrap_or(self.tick);
        self.base.poll(now);
        let fresh = self.state.poll(now);
        if let Some(s) = fresh {
            match self.unit.step(&s, &self.base.held().unwrap_or_default()) {
                Ok(mut cmd) => {
                    cmd.tick = self.tick;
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
        self.stale.period(fresh.is_some(), "passivity");
        Ok(PeriodDone {
            tick: self.tick,
            answered: fresh.map(|s| s.tick),
            state_stamp: stamp,
        })
    }

    fn quiet_period(&mut self) {
        self.stale.period(false, "passivity");
    }

    fn report(&self, stats: &transport::LoopStats) -> serde_json::Value {
        let channels = [
            (Channel::StateToPassivity, self.state.counts),
            (Channel::BaseToPassivity, self.base.counts),
        ];
        crate::node::report(stats, &channels, &[&self.stale])
    }
}
