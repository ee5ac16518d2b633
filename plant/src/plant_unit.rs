//! The plant as its node runs it: hold the last command of each input, integrate one `T_m`,
//! publish the state.

use crate::{Rk4, RobotState as State};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use model::{Data, Model};
use nalgebra::DVector;

/// The simulated robot behind the message interface. A hardware bridge takes its place by
/// offering the same inputs and the same state message.
pub struct PlantUnit {
    model: Model,
    data: Data,
    rk4: Rk4,
    state: State,
    force: DVector<f64>,
    t_m: f64,
    tick: u64,
    /// Add the PC command to the base wrench every period (`fast_rate`).
    pc_every_period: bool,
    arm: ArmCommand,
    base: BaseCommand,
    pc: PcCommand,
    /// The PC wrench that acted over the last period (reported in the state message).
    pc_applied: [f64; 6],
    /// The base controller's wrench (without the PC's) that acted over the last period.
    base_applied: [f64; 6],
    /// Energy absorbed through the base port since the start, per dof (J), see
    /// [`PlantUnit::e_true`].
    e_true: [f64; 6],
}

impl PlantUnit {
    pub fn new(model: Model, initial: State, t_m: f64, pc_every_period: bool) -> Self {
        let data = Data::new(&model);
        let rk4 = Rk4::new(&model);
        let force = DVector::zeros(model.nv());
        Self {
            model,
            data,
            rk4,
            state: initial,
            force,
            t_m,
            tick: 0,
            pc_every_period,
            arm: ArmCommand::default(),
            base: BaseCommand::default(),
            pc: PcCommand::default(),
            pc_applied: [0.0; 6],
            base_applied: [0.0; 6],
            e_true: [0.0; 6],
        }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Puts the robot at the state of message `m` (its tick, configuration, velocity and the
    /// PC wrench it reports), without allocating: the bridge's predictor starts each roll-out
    /// from the newest measurement this way.
    pub fn reset_to(&mut self, m: &PlantState) {
        self.state.set_from_message(m);
        self.tick = m.tick;
        self.pc_applied = m.pc_applied;
        self.base_applied = m.base_applied;
    }

    /// The true energy absorbed by the controller side of the base port since the start, per
    /// dof `[x, y, z, rx, ry, rz]` (J): `−∫ F'_b,i ẋ_b,i dt` with `F'_b` the whole wrench on
    /// the base (base controller and PC, eq. 22), integrated by the plant's RK4 at every stage
    /// ([`Rk4::base_work`]). Same sign as the observer's `E_obs` (eq. 19, absorbed positive),
    /// so the two can be compared period by period.
    pub fn e_true(&self) -> [f64; 6] {
        self.e_true
    }

    /// Latest commands; each is held until the next one arrives.
    pub fn set_arm(&mut self, c: &ArmCommand) {
        self.arm = *c;
    }
    pub fn set_base(&mut self, c: &BaseCommand) {
        self.base = *c;
    }
    pub fn set_pc(&mut self, c: &PcCommand) {
        self.pc = *c;
    }

    /// The state message for the current tick.
    pub fn message(&self) -> PlantState {
        let s = &self.state;
        let q = s.cfg.base_quat;
        PlantState {
            tick: self.tick,
            stamp_ns: 0,
            t_s: self.tick as f64 * self.t_m,
            n_joints: s.cfg.q.len() as u64,
            base_pos: s.cfg.base_pos.into(),
            base_quat: [q.w, q.i, q.j, q.k],
            q: messages::joint_array(s.cfg.q.as_slice()),
            base_vel: [s.nu[0], s.nu[1], s.nu[2]],
            base_omega: [s.nu[3], s.nu[4], s.nu[5]],
            dq: messages::joint_array(&s.nu.as_slice()[6..]),
            pc_applied: self.pc_applied,
            base_applied: self.base_applied,
        }
    }

    /// The wrench on the base over the coming period: `F'_b` of eq. (22) plus the PC command
    /// when it is applied at the fast rate.
    pub fn base_wrench(&self) -> [f64; 6] {
        self.actuation().wrench
    }

    /// The PC wrench the coming period will apply (the `pc_applied` of the next message).
    pub fn pc_applied_next(&self) -> [f64; 6] {
        self.actuation().pc
    }

    fn actuation(&self) -> messages::BaseActuation {
        messages::base_actuation(&self.base, &self.pc, self.pc_every_period)
    }

    /// Integrates one period `T_m` under the held commands (RK4) and advances the tick.
    pub fn step(&mut self) {
        let a = self.actuation();
        self.force.fixed_rows_mut::<6>(0).copy_from_slice(&a.wrench);
        // The model's joints (the loader keeps them within the message's capacity); a command
        // for fewer joints leaves the others at zero torque.
        let nj = self.model.nj().min(messages::MAX_JOINTS);
        self.force
            .rows_mut(6, nj)
            .copy_from_slice(&self.arm.tau[..nj]);
        self.pc_applied = a.pc;
        self.base_applied = self.base.f_b;
        self.rk4.step(
            &self.model,
            &mut self.data,
            &mut self.state,
            &self.force,
            self.t_m,
        );
        let w = self.rk4.base_work();
        for (e, wi) in self.e_true.iter_mut().zip(w.iter()) {
            *e -= wi;
        }
        self.tick += 1;
    }
}
