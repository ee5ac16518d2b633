//! The hardware emulator's logic: the robot on the far side of the wire.
//!
//! The plant's own dynamics ([`PlantUnit`]) behind the hardware contract: each period it takes
//! the newest valid command (else holds the last), integrates one `T_m`, and reports its state.
//! Until the first command arrives it holds still (powered, brakes on: no time passes for the
//! dynamics, so the run starts where the scenario says whenever the bridge comes up). When
//! commands stop for the configured number of periods, the link watchdog hands the actuators
//! to the plant's [`SafeState`] (joint damping, base damping hold) until commands resume. A stop
//! packet hands them to the safe state at once and for good (until the emulator restarts).

use crate::link_watchdog::{LinkHealth, LinkWatchdog};
use crate::wire::{CommandMsg, STATUS_SAFE, STATUS_STOPPED, STATUS_WAITING, StateMsg, StopMsg};
use messages::{ArmCommand, BaseCommand, PcCommand};
use plant::{PlantUnit, SafeState};

pub struct Emulator {
    plant: PlantUnit,
    safe: SafeState,
    watchdog: LinkWatchdog,
    held: CommandMsg,
    /// What the actuators applied over the last period.
    applied: CommandMsg,
    /// The stop packet obeyed, if one came, and the robot's tick when it came.
    stopped: Option<(StopMsg, u64)>,
    /// Largest joint torque applied, per joint slot (N m).
    max_abs_tau: [f64; crate::wire::MAX_JOINTS],
    /// Commands refused because their `n_joints` is not the robot's.
    wrong_joint_count: u64,
}

impl Emulator {
    /// The robot of `model` starting at `initial`, integrated every `t_m` s. The PC wrench of
    /// a command acts over the period it arrives in (the hardware adds it to the base wrench).
    pub fn new(
        model: model::Model,
        initial: plant::RobotState,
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
            stopped: None,
            max_abs_tau: [0.0; crate::wire::MAX_JOINTS],
            wrong_joint_count: 0,
        }
    }

    /// A stop packet: the safe state from the next period on, for good; commands that come
    /// later are ignored. A second stop changes nothing.
    pub fn stop(&mut self, msg: &StopMsg) {
        if self.stopped.is_none() {
            self.stopped = Some((*msg, self.plant.tick()));
        }
    }

    /// The stop obeyed, if any, with the tick it came at.
    pub fn stopped(&self) -> Option<(StopMsg, u64)> {
        self.stopped
    }

    /// Largest joint torque applied so far, per joint of the robot (N m).
    pub fn max_abs_tau(&self) -> &[f64] {
        &self.max_abs_tau[..self.nj()]
    }

    /// Commands refused because they were for another joint count than the robot's (each
    /// counts as no command that period, so the link watchdog sees them missing).
    pub fn wrong_joint_count(&self) -> u64 {
        self.wrong_joint_count
    }

    fn nj(&self) -> usize {
        self.plant.model().nj().min(crate::wire::MAX_JOINTS)
    }

    /// The state to report now.
    pub fn state(&self) -> StateMsg {
        let status = match (self.watchdog.health(), self.stopped) {
            (LinkHealth::Waiting, None) => STATUS_WAITING,
            (LinkHealth::Waiting, Some(_)) => STATUS_WAITING | STATUS_STOPPED,
            (_, Some(_)) => STATUS_SAFE | STATUS_STOPPED,
            (LinkHealth::Alive, None) => 0,
            (LinkHealth::Lost, None) => STATUS_SAFE,
        };
        StateMsg::from_plant(&self.plant.message(), status)
    }

    /// One period: `newest` is the newest valid command that arrived in it, if any. Stopped,
    /// the robot ignores it: the safe state acts (or, stopped before its first command, it
    /// keeps holding still).
    pub fn period(&mut self, newest: Option<&CommandMsg>) -> LinkHealth {
        let newest = if self.stopped.is_some() { None } else { newest };
        let nj = self.nj();
        let newest = newest.filter(|c| {
            let ok = c.n_joints as usize == nj;
            self.wrong_joint_count += u64::from(!ok);
            ok
        });
        if let Some(c) = newest {
            self.held = *c;
        }
        let health = self.watchdog.observe(newest.is_some());
        let safe = self.stopped.is_some() || health == LinkHealth::Lost;
        let cmd = match health {
            LinkHealth::Waiting => return health,
            LinkHealth::Alive if !safe => self.held,
            _ => {
                let s = self.plant.message();
                CommandMsg {
                    arm_state_tick: s.tick,
                    base_state_tick: s.tick,
                    n_joints: nj as u32,
                    tau: self.safe.arm_command(&s).tau,
                    base_wrench: self.safe.base_command(&s).f_b,
                    pc_wrench: [0.0; 6],
                }
            }
        };
        actuate(&mut self.plant, &cmd);
        for (m, t) in self.max_abs_tau.iter_mut().zip(&cmd.tau) {
            *m = m.max(t.abs());
        }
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
/// wrench, and the PC wrench added to it once (the hardware contract's reading of a command),
/// whichever rate the plant's own eq. (22) picks: the PC wrench is both the held base command's
/// and the newest PC command's.
pub(crate) fn actuate(plant: &mut PlantUnit, c: &CommandMsg) {
    plant.set_arm(&ArmCommand {
        n_joints: u64::from(c.n_joints),
        tau: c.tau,
        ..ArmCommand::default()
    });
    plant.set_base(&BaseCommand {
        f_b: c.base_wrench,
        f_pc: c.pc_wrench,
        ..BaseCommand::default()
    });
    plant.set_pc(&PcCommand {
        f_pc: c.pc_wrench,
        ..PcCommand::default()
    });
}
