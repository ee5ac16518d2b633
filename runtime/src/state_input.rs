//! A controller's plant-state input: the subscriber, the channel's impairment on it, the
//! newest period seen, and the staleness watch. What the three controllers' ports share.

use crate::controller_ports::PeriodDone;
use crate::node::{NodeShell, Staleness};
use anyhow::Result;
use impairment::ImpairedChannel;
use messages::PlantState;
use scenario::Channel;
use schedule::NodeId;
use transport::{Drain, Transport};

pub struct StateInput<B: Transport> {
    sub: B::Subscriber<PlantState>,
    channel: ImpairedChannel<PlantState>,
    stale: Staleness,
    node: &'static str,
    /// The newest period the plant has published (the tick the node's output belongs to).
    tick: u64,
}

impl<B: Transport> StateInput<B> {
    /// Channel `c` into `node`, read every `periods` periods `T_m` (the queue holds what the
    /// channel's delay needs over that span); stale after `stale_limit` of the node's periods.
    pub fn open(
        shell: &NodeShell,
        bus: &B,
        (c, node): (Channel, NodeId),
        periods: u64,
        stale_limit: u64,
    ) -> Result<Self> {
        Ok(Self {
            sub: shell.subscriber(bus, c, periods)?,
            channel: shell.setup.channel_polled_every(c, shell.clock(), periods),
            stale: Staleness::new("plant/state", stale_limit),
            node: node.name(),
            tick: 0,
        })
    }

    /// Takes everything that arrived into the channel; the plant's stamp of the newest state
    /// taken, if one came.
    pub fn drain(&mut self) -> Result<Option<u64>> {
        let (tick, channel) = (&mut self.tick, &mut self.channel);
        let mut stamp = None;
        self.sub.drain(|s| {
            *tick = s.tick;
            stamp = Some(s.stamp_ns);
            channel.offer(s);
        })?;
        Ok(stamp)
    }

    /// Channel time now: `wall_ns` in real time, the newest period on virtual time.
    pub fn now(&self, wall_ns: Option<u64>) -> u64 {
        wall_ns.unwrap_or(self.tick)
    }

    /// The state delivered by `now`, if a new one was (then it is the one held).
    pub fn poll(&mut self, now: u64) -> Option<PlantState> {
        self.channel.poll(now)
    }

    pub fn held(&self) -> Option<PlantState> {
        self.channel.held()
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// One of the node's periods: `fresh` if a new state was delivered.
    pub fn period(&mut self, fresh: bool) {
        self.stale.period(fresh, self.node);
    }

    /// The end of a period of a node that answers each fresh state (`fresh`, the newest
    /// taken stamped `stamp`): the staleness watch sees it, the runner gets its report.
    pub fn answered(&mut self, fresh: Option<PlantState>, stamp: Option<u64>) -> PeriodDone {
        self.period(fresh.is_some());
        PeriodDone {
            tick: self.tick,
            answered: fresh.map(|s| s.tick),
            state_stamp: stamp,
        }
    }

    /// What the channel did, for the node's report.
    pub fn counts(&self, c: Channel) -> (Channel, impairment::ChannelCounts) {
        (c, self.channel.counts)
    }

    pub fn staleness(&self) -> &Staleness {
        &self.stale
    }
}
