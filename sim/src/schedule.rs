//! The deterministic schedule: every unit, every channel, every period.

use crate::{DelayLine, PoseErrors, pose_errors};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use model::{Configuration, Data, forward_kinematics, kinetic_energy};
use nalgebra::{DVector, Quaternion, UnitQuaternion};
use plant::PlantUnit;
use scenario::Setup;

/// What happened in one period, as the recorder and the summary see it: the state `x(k)` at
/// its start and the commands the plant held over it.
#[derive(Clone, Copy, Debug)]
pub struct Tick {
    pub state: PlantState,
    pub arm: ArmCommand,
    pub base: BaseCommand,
    /// The passivity observer's output this period (`E_obs(k)`, `beta(k)`, `F_pc(k)`).
    pub pc: PcCommand,
    /// Wrench on the base over the period, PC included (`F'_b`, eq. 22).
    pub base_wrench: [f64; 6],
    /// PC part of `base_wrench`.
    pub pc_applied: [f64; 6],
    pub base_err: PoseErrors,
    pub ee_err: PoseErrors,
    pub kinetic_energy: f64,
}

/// Builds the [`Tick`] of a period from the plant and the commands it holds: the pose errors
/// and the kinetic energy need the model, so this keeps a workspace. The plant node uses it too,
/// so that its recording is the simulation's, byte for byte.
pub struct TickMaker<'a> {
    setup: &'a Setup,
    data: Data,
    /// The configuration and velocity of a state known only by its message (the bridge).
    cfg: Configuration,
    nu: DVector<f64>,
}

impl<'a> TickMaker<'a> {
    pub fn new(setup: &'a Setup) -> Self {
        Self {
            setup,
            data: Data::new(&setup.model),
            cfg: setup.initial.cfg.clone(),
            nu: setup.initial.nu.clone(),
        }
    }

    /// The period that starts at `state` (the plant's message) under the commands just given to
    /// the plant.
    pub fn make(
        &mut self,
        plant: &PlantUnit,
        state: PlantState,
        arm: ArmCommand,
        base: BaseCommand,
        pc: PcCommand,
    ) -> Tick {
        let s = plant.state();
        let (base_wrench, pc_applied) = (plant.base_wrench(), plant.pc_applied_next());
        Self::build(
            self.setup,
            &mut self.data,
            (&s.cfg, &s.nu),
            state,
            (arm, base, pc),
            (base_wrench, pc_applied),
        )
    }

    /// The same from the state message alone, for a node that has no plant of its own (the
    /// hardware bridge): the configuration is the message's, and the wrenches are those the
    /// simulated plant would apply under these commands.
    pub fn make_from_message(
        &mut self,
        state: PlantState,
        arm: ArmCommand,
        base: BaseCommand,
        pc: PcCommand,
    ) -> Tick {
        self.make_from_message_applied(state, arm, base, pc, (&base, &pc))
    }

    /// [`TickMaker::make_from_message`] when the commands that act differ from the ones just
    /// received (channel delays): the wrenches are those of `applied`, as the plant's are.
    pub fn make_from_message_applied(
        &mut self,
        state: PlantState,
        arm: ArmCommand,
        base: BaseCommand,
        pc: PcCommand,
        (applied_base, applied_pc): (&BaseCommand, &PcCommand),
    ) -> Tick {
        self.cfg.base_pos = state.base_pos.into();
        let [w, x, y, z] = state.base_quat;
        let quat = Quaternion::new(w, x, y, z);
        // Kept bit for bit when it is a unit quaternion (as the plant sends it).
        self.cfg.base_quat = if (quat.norm_squared() - 1.0).abs() < 1e-12 {
            UnitQuaternion::new_unchecked(quat)
        } else {
            UnitQuaternion::new_normalize(quat)
        };
        self.cfg.q.copy_from_slice(&state.q);
        let twist = state.base_twist();
        self.nu.fixed_rows_mut::<6>(0).copy_from_slice(&twist);
        self.nu
            .rows_mut(6, state.dq.len())
            .copy_from_slice(&state.dq);
        let pc_applied = if self.setup.pc_fast() {
            applied_pc.f_pc
        } else {
            applied_base.f_pc
        };
        let w = applied_base.wrench();
        let base_wrench = std::array::from_fn(|i| w[i] + pc_applied[i]);
        Self::build(
            self.setup,
            &mut self.data,
            (&self.cfg, &self.nu),
            state,
            (arm, base, pc),
            (base_wrench, pc_applied),
        )
    }

    fn build(
        setup: &Setup,
        data: &mut Data,
        (cfg, nu): (&Configuration, &DVector<f64>),
        state: PlantState,
        (arm, base, pc): (ArmCommand, BaseCommand, PcCommand),
        (base_wrench, pc_applied): ([f64; 6], [f64; 6]),
    ) -> Tick {
        let model = &setup.model;
        forward_kinematics(model, data, cfg);
        let base_err = pose_errors(
            &setup.base_desired.0,
            &setup.base_desired.1,
            &cfg.base_pos,
            &data.o_m[0].rotation,
        );
        let ee_err = pose_errors(
            &setup.ee_desired.0,
            &setup.ee_desired.1,
            &data.ee.translation,
            &data.ee.rotation,
        );
        Tick {
            state,
            arm,
            base,
            pc,
            base_wrench,
            pc_applied,
            base_err,
            ee_err,
            kinetic_energy: kinetic_energy(model, data, cfg, nu),
        }
    }
}

/// Why a run stopped early: the divergence guard saw a non-finite value or a bound exceeded.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct GuardTrip {
    /// The node whose output tripped the guard.
    pub node: String,
    pub signal: String,
    pub tick: u64,
    pub t_s: f64,
    pub value: f64,
}

impl std::fmt::Display for GuardTrip {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "divergence guard: {} `{}` = {} at t = {} s (tick {})",
            self.node, self.signal, self.value, self.t_s, self.tick
        )
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Periods run.
    pub ticks: u64,
    pub trip: Option<GuardTrip>,
}

/// The divergence guard on one period; `None` when all is well.
pub fn guard(setup: &Setup, t: &Tick) -> Option<GuardTrip> {
    let rule = &setup.file.verdict;
    let trip = |node: &str, signal: &str, value: f64| GuardTrip {
        node: node.to_string(),
        signal: signal.to_string(),
        tick: t.state.tick,
        t_s: t.state.t_s,
        value,
    };
    if !t.state.is_finite() {
        return Some(trip("plant", "state", f64::NAN));
    }
    let nonfinite = |v: &[f64]| v.iter().copied().find(|x| !x.is_finite());
    if let Some(v) = nonfinite(&t.arm.tau) {
        return Some(trip("arm_ctrl", "tau", v));
    }
    if let Some(v) = nonfinite(&t.base.f_b) {
        return Some(trip("base_ctrl", "f_b", v));
    }
    if let Some(v) = nonfinite(&t.pc.f_pc) {
        return Some(trip("passivity", "f_pc", v));
    }
    for (signal, e) in [
        ("base position error", &t.base_err),
        ("end-effector position error", &t.ee_err),
    ] {
        let n = e.pos.norm();
        if n > rule.guard_pos_m {
            return Some(trip("plant", signal, n));
        }
    }
    let rates = t.state.dq.iter().chain(&t.state.base_omega);
    if let Some(&r) = rates.clone().find(|r| r.abs() > rule.guard_rate_radps) {
        return Some(trip("plant", "joint or base angular rate", r));
    }
    None
}

/// Runs `setup` for its duration, handing every period to `sink` (which may stop the run with
/// its own error, e.g. a failed write). Allocates only before the first period.
pub fn run<E>(setup: &Setup, mut sink: impl FnMut(&Tick) -> Result<(), E>) -> Result<Outcome, E> {
    let d = &setup.file.delays;
    let mut plant = setup.plant_unit();
    let mut arm = setup.arm_unit();
    let mut base = setup.base_unit();
    let mut passivity = setup.passivity_unit();
    let mut maker = TickMaker::new(setup);

    let mut state_to_arm = DelayLine::new(d.state_to_arm);
    let mut state_to_base = DelayLine::new(d.state_to_base);
    let mut state_to_pc = DelayLine::new(d.state_to_passivity);
    let mut arm_to_plant = DelayLine::new(d.arm_to_plant);
    let mut arm_to_base = DelayLine::new(d.arm_to_base);
    let mut base_to_plant = DelayLine::new(d.base_to_plant);
    let mut base_to_pc = DelayLine::new(d.base_to_passivity);
    let mut pc_to_plant = DelayLine::new(d.pc_to_plant);
    let mut pc_to_base: DelayLine<PcCommand> = DelayLine::new(d.pc_to_base);

    // What each unit last produced (held by the receivers).
    let mut arm_out = ArmCommand::default();
    let mut base_out = BaseCommand::default();
    let mut pc_out = PcCommand::default();
    let mut trip = None;

    let mut k = 0;
    while k < setup.ticks {
        let state = plant.message();
        state_to_arm.push(state);
        state_to_base.push(state);
        state_to_pc.push(state);

        if let Some(s) = state_to_arm.get() {
            arm_out = arm.step(&s);
        }
        arm_to_plant.push(arm_out);
        arm_to_base.push(arm_out);

        if base.is_update_tick(k)
            && let Some(s) = state_to_base.get()
        {
            let a = arm_to_base.get().unwrap_or_default();
            let pc = pc_to_base.get().unwrap_or_default();
            base_out = base.step(k, &s, &a, &pc);
        }
        base_to_plant.push(base_out);
        base_to_pc.push(base_out);

        let mut pc_error = None;
        if let Some(s) = state_to_pc.get() {
            match passivity.step(&s, &base_to_pc.get().unwrap_or_default()) {
                Ok(out) => pc_out = out,
                Err(e) => pc_error = Some(e),
            }
        }
        pc_to_plant.push(pc_out);
        pc_to_base.push(pc_out);

        plant.set_arm(&arm_to_plant.get().unwrap_or_default());
        plant.set_base(&base_to_plant.get().unwrap_or_default());
        plant.set_pc(&pc_to_plant.get().unwrap_or_default());

        let tick = maker.make(&plant, state, arm_out, base_out, pc_out);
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
        if trip.is_some() {
            k += 1;
            break;
        }
        plant.step();
        k += 1;
    }
    Ok(Outcome { ticks: k, trip })
}
