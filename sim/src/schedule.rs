//! What one period produces and how it is judged: the [`Tick`] a recorder sees, the divergence
//! guard, the summary's record of the inputs. The runner is `in_process`, the robot's intake
//! `robot_side`.

use crate::{PoseErrors, pose_errors};
use impairment::ChannelCounts;
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use model::{Configuration, Data, forward_kinematics, kinetic_energy};
use nalgebra::DVector;
use plant::{InputGuard, PlantUnit, SafeEvent};
use scenario::Setup;

/// The commands the plant holds: the last delivered of each input.
pub type HeldInputs = (Option<ArmCommand>, Option<BaseCommand>, Option<PcCommand>);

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
    /// True energy absorbed through the base port up to `x(k)`, per dof (J, absorbed
    /// positive like `E_obs`): the plant's RK4 integral of `−F'_b · ẋ_b`
    /// (`plant::PlantUnit::e_true`). `None` where no plant of ours integrates the robot (the
    /// hardware bridge): not measured.
    pub e_true: Option<[f64; 6]>,
    pub base_err: PoseErrors,
    pub ee_err: PoseErrors,
    pub kinetic_energy: f64,
    /// Inputs in the safe state (bit 0 arm, 1 base, 2 passivity), see `plant::InputGuard`.
    pub safe_mask: u32,
    /// Age at the plant of the held arm, base and PC command: periods since it was published
    /// (-1: none yet). Delays show as a constant age, losses and outages as a rising one.
    pub cmd_age: [i64; 3],
}

impl Tick {
    /// Adds what the plant's input side knows: safe state and the age of each held command.
    pub fn with_inputs(mut self, inputs: &InputGuard, held: HeldInputs) -> Tick {
        let k = self.state.tick as i64;
        let age = |t: Option<u64>| t.map_or(-1, |t| k - t as i64);
        self.safe_mask = inputs.mask();
        self.cmd_age = [
            age(held.0.map(|c| c.tick)),
            age(held.1.map(|c| c.tick)),
            age(held.2.map(|c| c.tick)),
        ];
        self
    }
}

/// Builds the [`Tick`] of a period from the plant and the commands it holds: the pose errors
/// and the kinetic energy need the model, so this keeps a workspace. The plant node uses it too,
/// so that its recording is the simulation's, byte for byte.
pub struct TickMaker<'a> {
    setup: &'a Setup,
    data: Data,
    /// The configuration and velocity of a state known only by its message (the bridge).
    from_message: plant::RobotState,
}

impl<'a> TickMaker<'a> {
    pub fn new(setup: &'a Setup) -> Self {
        Self {
            setup,
            data: Data::new(setup.model()),
            from_message: setup.initial().clone(),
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
        let mut t = Self::build(
            self.setup,
            &mut self.data,
            (&s.cfg, &s.nu),
            state,
            (arm, base, pc),
            (base_wrench, pc_applied),
        );
        t.e_true = Some(plant.e_true());
        t
    }

    /// The same from the state message alone, for a node that has no plant of its own (the
    /// hardware bridge): the configuration is the message's, and the wrenches are those the
    /// simulated plant would apply under the commands that act, `applied` (which differ from
    /// the ones just received under channel delays), as the plant's are.
    pub fn make_from_message(
        &mut self,
        state: PlantState,
        arm: ArmCommand,
        base: BaseCommand,
        pc: PcCommand,
        (applied_base, applied_pc): (&BaseCommand, &PcCommand),
    ) -> Tick {
        self.from_message.set_from_message(&state);
        let a = messages::base_actuation(applied_base, applied_pc, self.setup.pc_every_period());
        let (base_wrench, pc_applied) = (a.wrench, a.pc);
        Self::build(
            self.setup,
            &mut self.data,
            (&self.from_message.cfg, &self.from_message.nu),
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
        let model = setup.model();
        forward_kinematics(model, data, cfg);
        // Against the references at the state's time (the set-points when they do not move).
        let (base_p, base_q) = setup.base_reference().pose(state.t_s);
        let (ee_p, ee_q) = setup.ee_reference().pose(state.t_s);
        let base_err = pose_errors(&base_p, &base_q, &cfg.base_pos, &data.o_m[0].rotation);
        let ee_err = pose_errors(&ee_p, &ee_q, &data.ee.translation, &data.ee.rotation);
        Tick {
            state,
            arm,
            base,
            pc,
            base_wrench,
            pc_applied,
            e_true: None,
            base_err,
            ee_err,
            kinetic_energy: kinetic_energy(model, data, cfg, nu),
            safe_mask: 0,
            cmd_age: [-1; 3],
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
    /// `stop` ended the run before its last period.
    pub interrupted: bool,
    /// When the plant put an input into its safe state.
    pub safe_events: Vec<SafeEvent>,
    /// What each channel did (sent, delivered, lost, ...), by channel name.
    pub channels: Vec<(&'static str, ChannelCounts)>,
}

/// The divergence guard on one period; `None` when all is well. Checks every number of every
/// message (a NaN or an infinity names its sender and field), then the bounds of `[verdict]`.
pub fn guard(setup: &Setup, t: &Tick) -> Option<GuardTrip> {
    let rule = setup.verdict();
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
    // Every number of every message, named by its sender and field.
    let fields: [(&str, &str, &[f64]); 8] = [
        ("arm_ctrl", "tau", &t.arm.tau),
        ("arm_ctrl", "f_m", &t.arm.f_m),
        ("arm_ctrl", "ee_pos", &t.arm.ee_pos),
        ("base_ctrl", "f_b", &t.base.f_b),
        ("base_ctrl", "f_pc", &t.base.f_pc),
        ("passivity", "f_pc", &t.pc.f_pc),
        ("passivity", "e_obs", &t.pc.e_obs),
        ("passivity", "beta", &t.pc.beta),
    ];
    for (node, signal, v) in fields {
        if let Some(x) = nonfinite(v) {
            return Some(trip(node, signal, x));
        }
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

/// The `"inputs"` entry of `summary.json`: when inputs went to the safe state, and what each
/// channel did.
pub fn inputs_report<'a>(
    safe_events: impl IntoIterator<Item = &'a SafeEvent>,
    channels: &[(&str, ChannelCounts)],
) -> serde_json::Value {
    let events: Vec<&SafeEvent> = safe_events.into_iter().collect();
    let channels: serde_json::Map<String, serde_json::Value> = channels
        .iter()
        .map(|(n, c)| (n.to_string(), serde_json::json!(c)))
        .collect();
    serde_json::json!({ "safe_state": events, "channels": channels })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn a_non_finite_number_in_any_message_names_its_node_and_field() {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../scenarios/paper_passivity_printed.toml");
        let setup = Setup::load(&path).expect("scenario");
        let plant = setup.plant_unit();
        let mut maker = TickMaker::new(&setup);
        let clean = maker.make(
            &plant,
            plant.message(),
            ArmCommand::default(),
            BaseCommand::default(),
            PcCommand::default(),
        );
        assert_eq!(guard(&setup, &clean), None);
        type Spoil = fn(&mut Tick);
        let cases: [(&str, &str, Spoil); 9] = [
            ("arm_ctrl", "tau", |t| t.arm.tau[6] = f64::NAN),
            ("arm_ctrl", "f_m", |t| t.arm.f_m[0] = f64::INFINITY),
            ("arm_ctrl", "ee_pos", |t| t.arm.ee_pos[2] = f64::NAN),
            ("base_ctrl", "f_b", |t| t.base.f_b[5] = f64::NEG_INFINITY),
            ("base_ctrl", "f_pc", |t| t.base.f_pc[1] = f64::NAN),
            ("passivity", "f_pc", |t| t.pc.f_pc[3] = f64::NAN),
            ("passivity", "e_obs", |t| t.pc.e_obs[4] = f64::INFINITY),
            ("passivity", "beta", |t| t.pc.beta[0] = f64::NAN),
            ("plant", "state", |t| t.state.dq[2] = f64::NAN),
        ];
        for (node, signal, spoil) in cases {
            let mut t = clean;
            spoil(&mut t);
            let trip = guard(&setup, &t).expect("tripped");
            assert_eq!((trip.node.as_str(), trip.signal.as_str()), (node, signal));
            let text = trip.to_string();
            assert!(text.contains(node) && text.contains(signal) && text.contains("t = 0 s"));
        }
    }
}
