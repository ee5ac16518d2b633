//! The base controller as its node runs it: every `T_b`, plant state and the arm's `F_m` in,
//! base wrench out (eq. 16), held by the receivers until the next update.

use crate::{BaseController, BaseInput};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use nalgebra::{Vector3, Vector6};

/// Eq. (16) on messages, plus eq. (22) as printed when the PC reaches the base at this rate.
pub struct BaseUnit {
    controller: BaseController,
    /// Add the latest PC wrench to the command at each update (`slow_rate`).
    pc_at_update: bool,
    /// A moving base reference (the tracking case); `None`: the controller's set-point.
    reference: Option<trajectory::Reference>,
}

impl BaseUnit {
    pub fn new(controller: BaseController, pc_at_update: bool) -> Self {
        Self {
            controller,
            pc_at_update,
            reference: None,
        }
    }

    /// Tracks `reference` (evaluated at the update tick's state time, held at `T_b`) instead
    /// of the controller's set-point.
    pub fn with_reference(mut self, reference: trajectory::Reference) -> Self {
        self.reference = Some(reference);
        self
    }

    pub fn controller(&self) -> &BaseController {
        &self.controller
    }

    /// Whether fast tick `k` is an update tick (`k % n == 0`).
    pub fn is_update_tick(&self, k: u64) -> bool {
        self.controller.is_update_tick(k)
    }

    /// The command for update tick `k` from the latest inputs: the scheduled (lock-step) form,
    /// where the hold is the controller's.
    pub fn step(
        &mut self,
        k: u64,
        state: &PlantState,
        arm: &ArmCommand,
        pc: &PcCommand,
    ) -> BaseCommand {
        let input = Self::input(state, arm);
        let f_b = match &self.reference {
            None => self.controller.tick(k, &input),
            Some(r) => self.controller.tick_tracking(k, state.t_s, &input, r),
        };
        self.command(k, state, f_b.into(), pc)
    }

    /// The command now, whatever the tick: the free-running form, where the node's own clock at
    /// period `T_b` decides when to update and the receivers hold the value.
    pub fn update(&mut self, state: &PlantState, arm: &ArmCommand, pc: &PcCommand) -> BaseCommand {
        let input = Self::input(state, arm);
        let f_b = match &self.reference {
            None => self.controller.compute(&input).f_b,
            Some(r) => crate::eq16_tracking(self.controller.gains(), r, state.t_s, &input).f_b,
        };
        self.command(state.tick, state, f_b.into(), pc)
    }

    fn command(&self, k: u64, state: &PlantState, f_b: [f64; 6], pc: &PcCommand) -> BaseCommand {
        BaseCommand {
            tick: k,
            state_tick: state.tick,
            stamp_ns: 0,
            f_b,
            f_pc: if self.pc_at_update { pc.f_pc } else { [0.0; 6] },
        }
    }

    fn input(state: &PlantState, arm: &ArmCommand) -> BaseInput {
        BaseInput {
            position: Vector3::from(state.base_pos),
            orientation: state.base_orientation(),
            twist: Vector6::from(state.base_twist()),
            ee_position: Vector3::from(arm.ee_pos),
            f_m: Vector6::from(arm.f_m),
        }
    }
}
