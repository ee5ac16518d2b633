//! The input side of whatever plays the robot on the bus (the plant node, or the bridge to
//! the hardware): the three command channels through their impairments, the launcher's word on
//! dead nodes, and the input watchdog that replaces a stale or dead input by the safe state.

use crate::node::NodeShell;
use anyhow::Result;
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState, Supervision};
use plant::Input;
use scenario::Channel;
use sim::RobotSide;
pub use sim::Taken;
use transport::{Bus, Drain, LoopStats, Transport, deadline};

pub struct PlantInputs<B: Transport = Bus> {
    arm_in: B::Subscriber<ArmCommand>,
    base_in: B::Subscriber<BaseCommand>,
    pc_in: B::Subscriber<PcCommand>,
    supervision: B::Subscriber<Supervision>,
    /// Channels, watchdog and the controllers' latest outputs: the same as `launcher sim`'s.
    pub robot: RobotSide,
}

impl<B: Transport> PlantInputs<B> {
    pub fn open(shell: &NodeShell, bus: &B) -> Result<Self> {
        Ok(Self {
            arm_in: shell.subscriber(bus, Channel::ArmToPlant, 1)?,
            base_in: shell.subscriber(bus, Channel::BaseToPlant, 1)?,
            pc_in: shell.subscriber(bus, Channel::PcToPlant, 1)?,
            supervision: bus.subscriber_buffered(1)?,
            robot: RobotSide::new(&shell.setup, shell.clock()),
        })
    }

    /// Everything that arrived for the period of `state`, at channel time `now`.
    pub fn take(&mut self, state: &PlantState, now: u64, stats: &mut LoopStats) -> Result<Taken> {
        let robot = &mut self.robot;
        self.arm_in.drain(|a| {
            if a.state_stamp_ns > 0 && a.stamp_ns >= a.state_stamp_ns {
                stats.latency(a.stamp_ns - a.state_stamp_ns);
            }
            robot.offer_arm(a);
        })?;
        self.base_in.drain(|b| robot.offer_base(b))?;
        self.pc_in.drain(|p| robot.offer_pc(p))?;
        let stamp = deadline::now_ns();
        self.note_supervision(state, stamp)?;
        Ok(self.robot.take(state, now, stamp))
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
                    self.robot.dead(input, state, stamp);
                }
            }
        }
        Ok(())
    }

    /// Tells the log which inputs went to the safe state, once at the end.
    pub fn log_safe_events(&self) {
        for e in self.robot.events() {
            tracing::warn!(input = ?e.input, reason = ?e.reason, t_s = e.t_s, "input in the safe state");
        }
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
