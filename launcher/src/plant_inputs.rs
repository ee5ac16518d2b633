//! The input side of whatever plays the robot on the bus (the plant node, or the bridge to
//! the hardware): the three command channels through their impairments, the launcher's word on
//! dead nodes, and the input watchdog that replaces a stale or dead input by the safe state.

use crate::node::NodeShell;
use anyhow::Result;
use impairment::{ChannelCounts, ImpairedChannel};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState, Supervision};
use plant::{Input, InputGuard};
use scenario::Channel;
use sim::HeldInputs;
use transport::{Bus, Drain, LoopStats, Transport, deadline};

pub struct PlantInputs<B: Transport = Bus> {
    arm_in: B::Subscriber<ArmCommand>,
    base_in: B::Subscriber<BaseCommand>,
    pc_in: B::Subscriber<PcCommand>,
    supervision: B::Subscriber<Supervision>,
    arm: ImpairedChannel<ArmCommand>,
    base: ImpairedChannel<BaseCommand>,
    pc: ImpairedChannel<PcCommand>,
    pub guard: InputGuard,
    /// The controllers' latest outputs as published (what the recording shows).
    pub raw: (ArmCommand, BaseCommand, PcCommand),
}

/// What one period's intake gives.
#[derive(Clone, Copy, Debug, Default)]
pub struct Taken {
    /// The last delivered message of each input (for the recording's ages).
    pub held: HeldInputs,
    /// What acts on the robot this period: the held commands or the safe state.
    pub commands: (ArmCommand, BaseCommand, PcCommand),
    /// Whether anything new was delivered.
    pub fresh: bool,
}

impl<B: Transport> PlantInputs<B> {
    pub fn open(shell: &NodeShell, bus: &B) -> Result<Self> {
        let (setup, clock) = (&shell.setup, shell.clock());
        Ok(Self {
            arm_in: shell.subscriber(bus, Channel::ArmToPlant, 1)?,
            base_in: shell.subscriber(bus, Channel::BaseToPlant, 1)?,
            pc_in: shell.subscriber(bus, Channel::PcToPlant, 1)?,
            supervision: bus.subscriber_buffered(1)?,
            arm: setup.channel(Channel::ArmToPlant, clock),
            base: setup.channel(Channel::BaseToPlant, clock),
            pc: setup.channel(Channel::PcToPlant, clock),
            guard: setup.input_guard(),
            raw: Default::default(),
        })
    }

    /// Everything that arrived for the period of `state`, at channel time `now`.
    pub fn take(&mut self, state: &PlantState, now: u64, stats: &mut LoopStats) -> Result<Taken> {
        let (arm, base, pc) = (&mut self.arm, &mut self.base, &mut self.pc);
        let raw = &mut self.raw;
        self.arm_in.drain(|a| {
            if a.state_stamp_ns > 0 && a.stamp_ns >= a.state_stamp_ns {
                stats.latency(a.stamp_ns - a.state_stamp_ns);
            }
            raw.0 = a;
            arm.offer(a);
        })?;
        self.base_in.drain(|b| {
            raw.1 = b;
            base.offer(b);
        })?;
        self.pc_in.drain(|p| {
            raw.2 = p;
            pc.offer(p);
        })?;
        let stamp = deadline::now_ns();
        self.note_supervision(state, stamp)?;
        let (held, fresh) = sim::plant_inputs(
            now,
            state.tick,
            &mut self.guard,
            &mut self.arm,
            &mut self.base,
            &mut self.pc,
        );
        self.guard.check(state, stamp);
        Ok(Taken {
            held,
            commands: self.guard.commands(state, held),
            fresh,
        })
    }

    /// The launcher's word on dead nodes: their inputs go to the safe state from the period of
    /// `state` on. Also called while a lock-step period waits for an answer that a dead node
    /// will never send, so that the death is on the record.
    pub fn note_supervision(&mut self, state: &PlantState, stamp: u64) -> Result<()> {
        if let Some(s) = self.supervision.latest()? {
            for (bit, input) in [
                (Supervision::ARM, Input::Arm),
                (Supervision::BASE, Input::Base),
                (Supervision::PASSIVITY, Input::Passivity),
            ] {
                if s.dead & bit != 0 {
                    self.guard.dead(input, state, stamp);
                }
            }
        }
        Ok(())
    }

    /// The failure the plant side saw: the first input latched into the safe state.
    pub fn failure(&self) -> Option<sim::Failure> {
        sim::Failure::from_safe_events(self.guard.events())
    }

    /// Tells the log which inputs went to the safe state, once at the end.
    pub fn log_safe_events(&self) {
        for e in self.guard.events() {
            tracing::warn!(input = ?e.input, reason = ?e.reason, t_s = e.t_s, "input in the safe state");
        }
    }

    /// The `"inputs"` entry of `summary.json`.
    pub fn report(&self) -> serde_json::Value {
        let channels: [(&str, ChannelCounts); 3] = [
            (Channel::ArmToPlant.name(), self.arm.counts),
            (Channel::BaseToPlant.name(), self.base.counts),
            (Channel::PcToPlant.name(), self.pc.counts),
        ];
        sim::inputs_report(self.guard.events(), &channels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use schedule::NodeId;

    #[test]
    fn supervision_bits_and_plant_inputs_follow_the_node_ids() {
        let pairs = [
            (NodeId::Arm, Supervision::ARM, Input::Arm),
            (NodeId::Base, Supervision::BASE, Input::Base),
            (NodeId::Passivity, Supervision::PASSIVITY, Input::Passivity),
        ];
        for (id, bit, input) in pairs {
            assert_eq!(id.supervision_bit(), bit, "{id}");
            assert_eq!(id.input_index(), Some(input as usize), "{id}");
        }
    }
}
