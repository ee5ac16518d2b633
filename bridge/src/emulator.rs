//! The hardware emulator's logic: the robot on the far side of the wire.
//!
//! The plant's own dynamics ([`PlantUnit`]) behind the hardware contract: each period it takes
//! the newest valid command (else holds the last), integrates one `T_m`, and reports its state.
//! Until the first command arrives it holds still (powered, brakes on: no time passes for the
//! dynamics, so the run starts where the scenario says whenever the bridge comes up). When
//! commands stop for the configured number of periods, the link watchdog hands the actuators
//! to the plant's [`SafeState`] (joint damping, base damping hold) until commands resume.

use crate::link_watchdog::{LinkHealth, LinkWatchdog};
use crate::wire::{CommandMsg, STATUS_SAFE, STATUS_WAITING, StateMsg};
use messages::{ArmCommand, BaseCommand, PcCommand};
use plant::{PlantUnit, SafeState};

pub struct Emulator {
    plant: PlantUnit,
    safe: SafeState,
    watchdog: LinkWatchdog,
    held: CommandMsg,
    /// What the actuators applied over the last period.
    applied: CommandMsg,
}

impl Emulator {
    /// The robot of `model` starting at `initial`, integrated every `t_m` s. The PC wrench of
    /// a command acts over the period it arrives in (the hardware adds it to the base wrench).
    pub fn new(
        model: model::Model,
        initial: plant::PlantState,
        t_m: f64,
        safe: SafeState,
        command_timeout_periods: u32,
    ) -> Self {
        Self {
            plant: PlantUnit::new(model, initial, t_m, true),
            safe,
            watchdog: LinkWatchdog::new(command_timeout_periods),
            held: CommandMsg::default(),
            applied: CommandMsg::default(),
        }
    }

    /// The state to report now.
    pub fn state(&self) -> StateMsg {
        let status = match self.watchdog.health() {
            LinkHealth::Waiting => STATUS_WAITING,
            LinkHealth::Alive => 0,
            LinkHealth::Lost => STATUS_SAFE,
        };
        StateMsg::from_plant(&self.plant.message(), status)
    }

    /// One period: `newest` is the newest valid command that arrived in it, if any.
    pub fn period(&mut self, newest: Option<&CommandMsg>) -> LinkHealth {
        if let Some(c) = newest {
            self.held = *c;
        }
        let health = self.watchdog.observe(newest.is_some());
        let cmd = match health {
            LinkHealth::Waiting => return health,
            LinkHealth::Alive => self.held,
            LinkHealth::Lost => {
                let s = self.plant.message();
                CommandMsg {
                    arm_state_tick: s.tick,
                    base_state_tick: s.tick,
                    tau: self.safe.arm_command(&s).tau,
                    base_wrench: self.safe.base_command(&s).wrench(),
                    pc_wrench: [0.0; 6],
                }
            }
        };
        actuate(&mut self.plant, &cmd);
        self.applied = cmd;
        self.plant.step();
        health
    }

    /// What acted over the last period.
    pub fn applied(&self) -> &CommandMsg {
        &self.applied
    }

    pub fn watchdog(&self) -> &LinkWatchdog {
        &self.watchdog
    }

    pub fn plant(&self) -> &PlantUnit {
        &self.plant
    }
}

/// Hands command `c` to the actuators of `plant` for the coming period: joint torques, base
/// wrench, and the PC wrench added to it (the hardware contract's reading of a command).
pub(crate) fn actuate(plant: &mut PlantUnit, c: &CommandMsg) {
    plant.set_arm(&ArmCommand {
        tau: c.tau,
        ..ArmCommand::default()
    });
    plant.set_base(&BaseCommand {
        f_b: c.base_wrench,
        ..BaseCommand::default()
    });
    plant.set_pc(&PcCommand {
        f_pc: c.pc_wrench,
        ..PcCommand::default()
    });
}
