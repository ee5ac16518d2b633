//! The in-process runner: the schedule ([`schedule::Schedule`]) on virtual time, every unit and
//! every channel in one process, one unit = one `T_m`.
//!
//! Messages travel through [`ImpairedChannel`]s; a unit publishes only when it computed
//! something new (the arm and the observer on a fresh state, the base controller on its update
//! periods), and receivers hold the last message delivered. The unit functions are those the
//! node processes call, so the lock-step processes record the same numbers, bit for bit.

use crate::{GuardTrip, Outcome, Tick, TickMaker, guard, plant_inputs};
use arm_ctrl::ArmUnit;
use base_ctrl::BaseUnit;
use impairment::{Clock, ImpairedChannel};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use passivity::{PassivityError, PassivityUnit};
use scenario::{Channel, Setup};
use schedule::NodeId;

/// The three controllers, their input channels, and what each last produced (what the
/// recording shows as its output).
struct Controllers {
    arm: ArmUnit,
    base: BaseUnit,
    passivity: PassivityUnit,
    state_to_arm: ImpairedChannel<PlantState>,
    state_to_base: ImpairedChannel<PlantState>,
    state_to_pc: ImpairedChannel<PlantState>,
    arm_to_plant: ImpairedChannel<ArmCommand>,
    arm_to_base: ImpairedChannel<ArmCommand>,
    base_to_plant: ImpairedChannel<BaseCommand>,
    base_to_pc: ImpairedChannel<BaseCommand>,
    pc_to_plant: ImpairedChannel<PcCommand>,
    pc_to_base: ImpairedChannel<PcCommand>,
    arm_out: ArmCommand,
    base_out: BaseCommand,
    pc_out: PcCommand,
}

impl Controllers {
    fn new(setup: &Setup) -> Self {
        let clock = Clock::Virtual {
            t_m_s: setup.t_m_s(),
        };
        Self {
            arm: setup.arm_unit(),
            base: setup.base_unit(),
            passivity: setup.passivity_unit(),
            state_to_arm: setup.channel(Channel::StateToArm, clock),
            state_to_base: setup.channel(Channel::StateToBase, clock),
            state_to_pc: setup.channel(Channel::StateToPassivity, clock),
            arm_to_plant: setup.channel(Channel::ArmToPlant, clock),
            arm_to_base: setup.channel(Channel::ArmToBase, clock),
            base_to_plant: setup.channel(Channel::BaseToPlant, clock),
            base_to_pc: setup.channel(Channel::BaseToPassivity, clock),
            pc_to_plant: setup.channel(Channel::PcToPlant, clock),
            pc_to_base: setup.channel(Channel::PcToBase, clock),
            arm_out: ArmCommand::default(),
            base_out: BaseCommand::default(),
            pc_out: PcCommand::default(),
        }
    }

    fn publish_state(&mut self, state: PlantState) {
        self.state_to_arm.offer(state);
        self.state_to_base.offer(state);
        self.state_to_pc.offer(state);
    }

    /// One controller's turn in period `k`: it takes its inputs every period (receivers hold)
    /// and computes where `due`. The observer's error, if it had one, is returned.
    fn turn(&mut self, unit: NodeId, k: u64, due: bool) -> Option<PassivityError> {
        match unit {
            NodeId::Arm => {
                if let Some(s) = self.state_to_arm.poll(k).filter(|_| due) {
                    self.arm_out = self.arm.step(&s);
                    self.arm_out.tick = k;
                    self.arm_to_plant.offer(self.arm_out);
                    self.arm_to_base.offer(self.arm_out);
                }
            }
            NodeId::Base => {
                self.state_to_base.poll(k);
                self.arm_to_base.poll(k);
                self.pc_to_base.poll(k);
                if due && let Some(s) = self.state_to_base.held() {
                    let a = self.arm_to_base.held().unwrap_or_default();
                    let pc = self.pc_to_base.held().unwrap_or_default();
                    self.base_out = self.base.step(k, &s, &a, &pc);
                    self.base_out.tick = k;
                    self.base_to_plant.offer(self.base_out);
                    self.base_to_pc.offer(self.base_out);
                }
            }
            NodeId::Passivity => {
                self.base_to_pc.poll(k);
                let s = self.state_to_pc.poll(k).filter(|_| due)?;
                let base = self.base_to_pc.held().unwrap_or_default();
                match self.passivity.step(&s, &base) {
                    Ok(out) => {
                        self.pc_out = out;
                        self.pc_out.tick = k;
                        self.pc_to_plant.offer(self.pc_out);
                        self.pc_to_base.offer(self.pc_out);
                    }
                    Err(e) => return Some(e),
                }
            }
            NodeId::Plant => {}
        }
        None
    }

    fn channels(&self) -> Vec<(&'static str, impairment::ChannelCounts)> {
        [
            (Channel::StateToArm, self.state_to_arm.counts),
            (Channel::StateToBase, self.state_to_base.counts),
            (Channel::StateToPassivity, self.state_to_pc.counts),
            (Channel::ArmToPlant, self.arm_to_plant.counts),
            (Channel::ArmToBase, self.arm_to_base.counts),
            (Channel::BaseToPlant, self.base_to_plant.counts),
            (Channel::BaseToPassivity, self.base_to_pc.counts),
            (Channel::PcToPlant, self.pc_to_plant.counts),
            (Channel::PcToBase, self.pc_to_base.counts),
        ]
        .map(|(c, n)| (c.name(), n))
        .into_iter()
        .collect()
    }
}

/// Runs `setup` for its duration, handing every period to `sink` (which may stop the run with
/// its own error, e.g. a failed write). Allocates only before the first period.
pub fn run<E>(setup: &Setup, sink: impl FnMut(&Tick) -> Result<(), E>) -> Result<Outcome, E> {
    run_until(setup, || false, sink)
}

/// [`run`] that `stop` can end before the next period (a signal): the periods run so far are
/// in the outcome, `interrupted` set.
pub fn run_until<E>(
    setup: &Setup,
    stop: impl Fn() -> bool,
    mut sink: impl FnMut(&Tick) -> Result<(), E>,
) -> Result<Outcome, E> {
    let schedule = setup.schedule();
    let mut plant = setup.plant_unit();
    let mut c = Controllers::new(setup);
    let mut maker = TickMaker::new(setup);
    let mut inputs = setup.input_guard();
    let mut trip = None;
    let mut k = 0;
    let mut interrupted = false;
    while k < setup.ticks() {
        if stop() {
            interrupted = true;
            break;
        }
        let state = plant.message();
        c.publish_state(state);
        // Each controller's turn, in the schedule's order; it computes where the plan says.
        let plan = schedule.plan(k);
        let mut pc_error = None;
        for unit in schedule.controllers() {
            pc_error = pc_error.or(c.turn(unit, k, plan.computes(unit)));
        }
        let (held, _) = plant_inputs(
            k,
            k,
            &mut inputs,
            &mut c.arm_to_plant,
            &mut c.base_to_plant,
            &mut c.pc_to_plant,
        );
        inputs.check(&state, 0);
        inputs.apply(&mut plant, &state, held);
        let tick = maker
            .make(&plant, state, c.arm_out, c.base_out, c.pc_out)
            .with_inputs(&inputs, held);
        sink(&tick)?;
        trip = guard(setup, &tick).or_else(|| {
            pc_error.map(|e| GuardTrip {
                node: "passivity".into(),
                signal: e.to_string(),
                tick: k,
                t_s: state.t_s,
                value: f64::NAN,
            })
        });
        k += 1;
        if trip.is_some() {
            break;
        }
        plant.step();
    }
    Ok(Outcome {
        ticks: k,
        trip,
        interrupted,
        safe_events: inputs.events().copied().collect(),
        channels: c.channels(),
    })
}
