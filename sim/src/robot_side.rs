//! The robot side of a run, the one type the in-process runner, the plant node and the
//! hardware bridge share: the three command channels into the robot through their impairments,
//! the input watchdog with its safe state (`plant::InputGuard`), the named commands that act
//! over a period, and the period's record for the recorders.
//!
//! Eq. (22) (base wrench `F'_b = F_b + F_pc`) is applied where the commands act, by
//! `messages::base_actuation`, in the plant (`PlantUnit`) and the bridge's wire command alike.

use crate::{HeldInputs, Tick, TickMaker, inputs_report};
use impairment::{ChannelCounts, Clock, ImpairedChannel};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use plant::{Input, InputGuard, PlantUnit, SafeEvent};
use scenario::{Channel, Setup};

/// One command of each controller.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Commands {
    pub arm: ArmCommand,
    pub base: BaseCommand,
    pub pc: PcCommand,
}

/// What one period's intake gives.
#[derive(Clone, Copy, Debug, Default)]
pub struct Taken {
    /// The last delivered message of each input (for the recording's ages).
    pub held: HeldInputs,
    /// What acts on the robot this period: the held commands or the safe state.
    pub commands: Commands,
    /// Whether anything new was delivered.
    pub fresh: bool,
}

impl Taken {
    /// Gives the plant the commands that act over the period.
    pub fn apply(&self, plant: &mut PlantUnit) {
        plant.set_arm(&self.commands.arm);
        plant.set_base(&self.commands.base);
        plant.set_pc(&self.commands.pc);
    }
}

/// The robot side's channels, watchdog and the controllers' latest outputs.
pub struct RobotSide {
    arm: ImpairedChannel<ArmCommand>,
    base: ImpairedChannel<BaseCommand>,
    pc: ImpairedChannel<PcCommand>,
    pub guard: InputGuard,
    /// The controllers' latest outputs as published (what the recording shows).
    pub raw: Commands,
}

impl RobotSide {
    /// The scenario's channels into the robot on `clock`, and its input watchdog.
    pub fn new(setup: &Setup, clock: Clock) -> Self {
        Self {
            arm: setup.channel(Channel::ArmToPlant, clock),
            base: setup.channel(Channel::BaseToPlant, clock),
            pc: setup.channel(Channel::PcToPlant, clock),
            guard: setup.input_guard(),
            raw: Commands::default(),
        }
    }

    pub fn offer_arm(&mut self, c: ArmCommand) {
        self.raw.arm = c;
        self.arm.offer(c);
    }

    pub fn offer_base(&mut self, c: BaseCommand) {
        self.raw.base = c;
        self.base.offer(c);
    }

    pub fn offer_pc(&mut self, c: PcCommand) {
        self.raw.pc = c;
        self.pc.offer(c);
    }

    /// The intake of the period of `state` at channel time `now` (`state.tick` on virtual
    /// time): what was delivered is fresh for the watchdog, inputs quiet past their limit go to
    /// the safe state (stamped `stamp_ns`), and the commands that act are the held ones or the
    /// safe state's.
    pub fn take(&mut self, state: &PlantState, now: u64, stamp_ns: u64) -> Taken {
        let k = state.tick;
        let mut fresh = false;
        if self.arm.poll(now).is_some() {
            self.guard.fresh(Input::Arm, k);
            fresh = true;
        }
        if self.base.poll(now).is_some() {
            self.guard.fresh(Input::Base, k);
            fresh = true;
        }
        if self.pc.poll(now).is_some() {
            self.guard.fresh(Input::Passivity, k);
            fresh = true;
        }
        let held = (self.arm.held(), self.base.held(), self.pc.held());
        self.guard.check(state, stamp_ns);
        let (arm, base, pc) = self.guard.commands(state, held);
        Taken {
            held,
            commands: Commands { arm, base, pc },
            fresh,
        }
    }

    /// A controller that died: its input is in the safe state from the period of `state` on.
    pub fn dead(&mut self, input: Input, state: &PlantState, stamp_ns: u64) {
        self.guard.dead(input, state, stamp_ns);
    }

    /// The period that starts at `state` as the recorders see it, the commands of `taken`
    /// given to `plant` first (a plant of ours integrates them).
    pub fn tick(
        &self,
        maker: &mut TickMaker,
        plant: &mut PlantUnit,
        state: PlantState,
        taken: &Taken,
    ) -> Tick {
        taken.apply(plant);
        let Commands { arm, base, pc } = self.raw;
        maker
            .make(plant, state, arm, base, pc)
            .with_inputs(&self.guard, taken.held)
    }

    /// The same for a robot known only by its messages (the bridge): the wrenches are those
    /// of the commands that acted.
    pub fn tick_from_message(
        &self,
        maker: &mut TickMaker,
        state: PlantState,
        taken: &Taken,
    ) -> Tick {
        let Commands { arm, base, pc } = self.raw;
        let applied = (&taken.commands.base, &taken.commands.pc);
        maker
            .make_from_message(state, arm, base, pc, applied)
            .with_inputs(&self.guard, taken.held)
    }

    pub fn events(&self) -> impl Iterator<Item = &SafeEvent> {
        self.guard.events()
    }

    /// What each channel into the robot did, by channel name.
    pub fn channels(&self) -> [(&'static str, ChannelCounts); 3] {
        [
            (Channel::ArmToPlant.name(), self.arm.counts),
            (Channel::BaseToPlant.name(), self.base.counts),
            (Channel::PcToPlant.name(), self.pc.counts),
        ]
    }

    /// The `"inputs"` entry of `summary.json`.
    pub fn report(&self) -> serde_json::Value {
        inputs_report(self.guard.events(), &self.channels())
    }

    /// The failure the robot side saw: the first input latched into the safe state.
    pub fn failure(&self) -> Option<crate::Failure> {
        crate::Failure::from_safe_events(self.guard.events())
    }
}
