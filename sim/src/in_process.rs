//! The in-process runner: the schedule ([`schedule::Schedule`]) on virtual time, every unit and
//! every channel in one process, one unit = one `T_m`.
//!
//! Messages travel through [`ImpairedChannel`]s; a unit publishes only when it computed
//! something new (the arm and the observer on a fresh state, the base controller on its update
//! periods), and receivers hold the last message delivered. The unit functions are those the
//! node processes call, so the lock-step processes record the same numbers, bit for bit.

use crate::{GuardTrip, Outcome, RobotSide, Tick, TickMaker, guard};
use arm_ctrl::ArmUnit;
use base_ctrl::BaseUnit;
use impairment::{Clock, ImpairedChannel};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use passivity::{PassivityError, PassivityUnit};
use scenario::{Channel, Setup};
use schedule::NodeId;

/// The three controllers and their input channels (their outputs to the robot go into the
/// robot side's channels).
struct Controllers {
    arm: ArmUnit,
    base: BaseUnit,
    passivity: PassivityUnit,
    state_to_arm: ImpairedChannel<PlantState>,
    state_to_base: ImpairedChannel<PlantState>,
    state_to_pc: ImpairedChannel<PlantState>,
    arm_to_base: ImpairedChannel<ArmCommand>,
    base_to_pc: ImpairedChannel<BaseCommand>,
    pc_to_base: ImpairedChannel<PcCommand>,
}

impl Controllers {
    fn new(setup: &Setup, clock: Clock) -> Self {
        Self {
            arm: setup.arm_unit(),
            base: setup.base_unit(),
            passivity: setup.passivity_unit(),
            state_to_arm: setup.channel(Channel::StateToArm, clock),
            state_to_base: setup.channel(Channel::StateToBase, clock),
            state_to_pc: setup.channel(Channel::StateToPassivity, clock),
            arm_to_base: setup.channel(Channel::ArmToBase, clock),
            base_to_pc: setup.channel(Channel::BaseToPassivity, clock),
            pc_to_base: setup.channel(Channel::PcToBase, clock),
        }
    }

    fn publish_state(&mut self, state: PlantState) {
        self.state_to_arm.offer(state);
        self.state_to_base.offer(state);
        self.state_to_pc.offer(state);
    }

    /// One controller's turn in period `k`: it takes its inputs every period (receivers hold)
    /// and computes where `due`. The observer's error, if it had one, is returned.
    fn turn(
        &mut self,
        robot: &mut RobotSide,
        unit: NodeId,
        k: u64,
        due: bool,
    ) -> Option<PassivityError> {
        match unit {
            NodeId::Arm => {
                if let Some(s) = self.state_to_arm.poll(k).filter(|_| due) {
                    let mut out = self.arm.step(&s);
                    out.tick = k;
                    robot.offer_arm(out);
                    self.arm_to_base.offer(out);
                }
            }
            NodeId::Base => {
                self.state_to_base.poll(k);
                self.arm_to_base.poll(k);
                self.pc_to_base.poll(k);
                if due && let Some(s) = self.state_to_base.held() {
                    let a = self.arm_to_base.held().unwrap_or_default();
                    let pc = self.pc_to_base.held().unwrap_or_default();
                    let mut out = self.base.step(k, &s, &a, &pc);
                    out.tick = k;
                    robot.offer_base(out);
                    self.base_to_pc.offer(out);
                }
            }
            NodeId::Passivity => {
                self.base_to_pc.poll(k);
                let s = self.state_to_pc.poll(k).filter(|_| due)?;
                let base = self.base_to_pc.held().unwrap_or_default();
                match self.passivity.step(&s, &base) {
                    Ok(mut out) => {
                        out.tick = k;
                        robot.offer_pc(out);
                        self.pc_to_base.offer(out);
                    }
                    Err(e) => return Some(e),
                }
            }
            NodeId::Plant => {}
        }
        None
    }

    /// What every channel did, by name: the controllers' inputs, then the robot's.
    fn channels(&self, robot: &RobotSide) -> Vec<(&'static str, impairment::ChannelCounts)> {
        let mine = [
            (Channel::StateToArm, self.state_to_arm.counts),
            (Channel::StateToBase, self.state_to_base.counts),
            (Channel::StateToPassivity, self.state_to_pc.counts),
            (Channel::ArmToBase, self.arm_to_base.counts),
            (Channel::BaseToPassivity, self.base_to_pc.counts),
            (Channel::PcToBase, self.pc_to_base.counts),
        ];
        mine.map(|(c, n)| (c.name(), n))
            .into_iter()
            .chain(robot.channels())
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
    let clock = Clock::Virtual {
        t_m_s: setup.t_m_s(),
    };
    let mut plant = setup.plant_unit();
    let mut c = Controllers::new(setup, clock);
    let mut robot = RobotSide::new(setup, clock);
    let mut maker = TickMaker::new(setup);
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
            pc_error = pc_error.or(c.turn(&mut robot, unit, k, plan.computes(unit)));
        }
        let taken = robot.take(&state, k, 0);
        let tick = robot.tick(&mut maker, &mut plant, state, &taken);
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
        safe_events: robot.events().copied().collect(),
        channels: c.channels(&robot),
    })
}
