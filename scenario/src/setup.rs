//! A validated scenario and the units it builds.

use crate::arm_gains::{ArmGainsError, arm_gains};
use crate::desired_poses::desired_poses;
use crate::initial_state::initial_state;
use crate::robot::load_robot;
use crate::validation::{settle_window_within_run, validate};
use crate::{
    BridgeConfig, Channel, FieldError, Record, ScenarioError, ScenarioFile, VerdictRule, Watchdog,
};
use arm_ctrl::{ArmController, ArmTracking, ArmUnit};
use base_ctrl::{BaseController, BaseUnit};
use impairment::{Clock, ImpairedChannel};
use messages::Stamped;
use model::Model;
use nalgebra::{Matrix6, UnitQuaternion, Vector3};
use passivity::{BaseSpring, PassivityUnit, PcApplication, PortPassivity};
use plant::{InputGuard, PlantUnit, RobotState};
use std::path::{Path, PathBuf};
use trajectory::Reference;

/// A scenario checked in full, with its robot loaded and its set-points computed.
///
/// Read it through the accessors ([`Setup::t_m_s`], [`Setup::model`], ...): the fields are the
/// scenario crate's, so that a `Setup` is always one that passed every check.
#[derive(Clone, Debug)]
pub struct Setup {
    pub(crate) file: ScenarioFile,
    /// The scenario file (for messages and for resolving `robot`).
    pub(crate) path: PathBuf,
    pub(crate) model: Model,
    /// `n = T_b / T_m`.
    pub(crate) ratio: u32,
    /// Number of fast periods to run.
    pub(crate) ticks: u64,
    pub(crate) initial: RobotState,
    pub(crate) base_desired: (Vector3<f64>, UnitQuaternion<f64>),
    pub(crate) ee_desired: (Vector3<f64>, UnitQuaternion<f64>),
    /// The references: the set-points, moved by `[tracking]` if it says so.
    ee_reference: Reference,
    base_reference: Reference,
    /// `Λ₀` of the arm's feed-forward (`arm_ctrl::tracking_pd`), when the end effector moves.
    ee_lambda0: Option<Matrix6<f64>>,
    /// The controllers as configured, built once here so that building them is the check.
    arm: ArmController,
    base: BaseController,
    port: PortPassivity,
}

impl Setup {
    /// Reads, parses and validates a scenario file, and loads its robot.
    pub fn load(path: impl AsRef<Path>) -> Result<Setup, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let setup = Setup::new(ScenarioFile::parse(&text, path)?, path)?;
        // After the file's own checks, so that a bad `duration_s` is told as such.
        settle_window_within_run(setup.file()).map_err(|e| e.in_file(path))?;
        Ok(setup)
    }

    /// [`Setup::load`] with command-line channel impairments applied on top of the file's
    /// (`--impair CHANNEL:key=value,...`, see [`crate::Channels::apply_override`]).
    pub fn load_with(path: impl AsRef<Path>, impair: &[String]) -> Result<Setup, ScenarioError> {
        if impair.is_empty() {
            return Setup::load(path);
        }
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut file = ScenarioFile::parse(&text, path)?;
        for arg in impair {
            file.channels
                .apply_override(arg)
                .map_err(|message| ScenarioError::Argument {
                    arg: "--impair".into(),
                    message,
                })?;
        }
        let setup = Setup::new(file, path)?;
        settle_window_within_run(setup.file()).map_err(|e| e.in_file(path))?;
        Ok(setup)
    }

    /// Validates a parsed scenario; `path` is where it came from (the robot is found relative
    /// to it). The checks that need no robot come first, then the robot, the initial state,
    /// the set-points and the controllers made from them.
    pub fn new(file: ScenarioFile, path: &Path) -> Result<Setup, ScenarioError> {
        let checked = validate(&file).map_err(|e| e.in_file(path))?;
        let mut model = load_robot(&file, path)?;
        crate::model_overrides::apply(&file.model, &mut model, &file.accept_nonphysical_inertia)
            .map_err(|e| e.in_file(path))?;
        let initial = initial_state(&model, &file.initial);
        let desired = desired_poses(&model, &initial, &file.initial);
        let arm_gains = arm_gains(&file.arm, &model, &initial.cfg).map_err(|e| {
            match e {
                ArmGainsError::Param(e) => FieldError::from(e).within("arm"),
                ArmGainsError::Singular(e) => FieldError::new(
                    "arm.damping_ratio",
                    format!("{e} at the initial configuration `initial.q_rad`"),
                ),
            }
            .in_file(path)
        })?;
        let arm = ArmController::new(arm_gains, desired.ee.0, desired.ee.1);
        let (base_position, base_orientation) = desired.base;
        let base = BaseController::new(
            checked.base_gains,
            base_position,
            base_orientation,
            checked.ratio,
        )
        .map_err(|e| FieldError::new("t_b_s", e.to_string()).in_file(path))?;
        let tracking = &file.tracking;
        let ee_reference = crate::tracking::reference("ee", &desired.ee, tracking.ee.as_ref())
            .map_err(|e| e.in_file(path))?;
        let base_reference =
            crate::tracking::reference("base", &desired.base, tracking.base.as_ref())
                .map_err(|e| e.in_file(path))?;
        let ee_lambda0 = if ee_reference.is_moving() {
            let (_, lambda) = crate::arm_gains::linearize(&model, &initial.cfg).map_err(|e| {
                FieldError::new("tracking.ee", format!("{e} at `initial.q_rad`")).in_file(path)
            })?;
            Some(lambda)
        } else {
            None
        };
        Ok(Setup {
            ee_reference,
            base_reference,
            ee_lambda0,
            arm,
            base,
            port: checked.port,
            file,
            path: path.to_path_buf(),
            model,
            ratio: checked.ratio,
            ticks: checked.ticks,
            initial,
            base_desired: desired.base,
            ee_desired: desired.ee,
        })
    }

    /// The scenario as written (validated); the accessors below name what most readers need.
    pub fn file(&self) -> &ScenarioFile {
        &self.file
    }

    /// The scenario file (for messages and for resolving `robot`).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The scenario's short name (figure titles, output folders).
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// `T_m` (s): the period of the arm controller and the observer, and the plant's step.
    pub fn t_m_s(&self) -> f64 {
        self.file.t_m_s
    }

    /// `T_b = n T_m` (s): the base controller's period.
    pub fn t_b_s(&self) -> f64 {
        self.file.t_b_s
    }

    /// `n = T_b / T_m`.
    pub fn ratio(&self) -> u32 {
        self.ratio
    }

    /// Number of fast periods to run.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The robot, loaded from the scenario's URDF.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The plant's state at `t = 0`.
    pub fn initial(&self) -> &RobotState {
        &self.initial
    }

    /// The base's desired pose (its centre of mass in world), eq. (16).
    pub fn base_desired(&self) -> &(Vector3<f64>, UnitQuaternion<f64>) {
        &self.base_desired
    }

    /// The end effector's desired pose in world, eq. (15).
    pub fn ee_desired(&self) -> &(Vector3<f64>, UnitQuaternion<f64>) {
        &self.ee_desired
    }

    /// The end effector's reference (its set-point, moved by `[tracking.ee]`).
    pub fn ee_reference(&self) -> &Reference {
        &self.ee_reference
    }

    /// The base's reference (its set-point, moved by `[tracking.base]`).
    pub fn base_reference(&self) -> &Reference {
        &self.base_reference
    }

    /// How the run is judged.
    pub fn verdict(&self) -> &VerdictRule {
        &self.file.verdict
    }

    /// What is written per period.
    pub fn record(&self) -> &Record {
        &self.file.record
    }

    /// When an input is stale, and the safe state.
    pub fn watchdog(&self) -> &Watchdog {
        &self.file.watchdog
    }

    /// The hardware bridge's settings.
    pub fn bridge(&self) -> &BridgeConfig {
        &self.file.bridge
    }

    /// The arm controller's validated gains `K_Pm`, `K_Dm` (eq. 15).
    pub fn arm_gains(&self) -> &arm_ctrl::PdGains {
        self.arm.gains()
    }

    /// The base controller's validated gains `K_Pb`, `K_Db` (eq. 16).
    pub fn base_gains(&self) -> &arm_ctrl::PdGains {
        self.base.gains()
    }

    /// Whether the PC force reaches the base at the fast rate (`fast_rate`) rather than with
    /// the base controller's command (`slow_rate`, eq. 22 as printed).
    pub fn pc_every_period(&self) -> bool {
        self.file.passivity.enabled && self.file.passivity.application == PcApplication::FastRate
    }

    /// Who runs in which period, in which order ([`schedule::paper_units`] at this scenario's
    /// rate ratio): the one schedule every runner executes.
    pub fn schedule(&self) -> schedule::Schedule {
        schedule::Schedule::paper(u64::from(self.ratio))
    }

    pub fn arm_unit(&self) -> ArmUnit {
        let unit = ArmUnit::new(self.model.clone(), self.arm);
        match self.ee_lambda0 {
            Some(lambda0) if self.ee_reference.is_moving() => unit.with_tracking(ArmTracking {
                reference: self.ee_reference.clone(),
                lambda0,
            }),
            _ => unit,
        }
    }

    pub fn base_unit(&self) -> BaseUnit {
        let unit = BaseUnit::new(
            self.base,
            self.file.passivity.enabled && !self.pc_every_period(),
        );
        if self.base_reference.is_moving() {
            unit.with_reference(self.base_reference.clone())
        } else {
            unit
        }
    }

    /// The observer and PC, with the base controller's spring (stiffness and set-point) for
    /// `budget = "spring"` and the robot model for the damping limit (`beta_limit`).
    pub fn passivity_unit(&self) -> PassivityUnit {
        let kp = self.base.gains().kp();
        let spring = BaseSpring {
            kp: std::array::from_fn(|i| kp[(i, i)]),
            position: self.base_desired.0,
            orientation: self.base_desired.1,
        };
        // The PC's loop: the state to the observer, its force to the plant (damping_limit).
        let delay =
            self.latency_ticks(Channel::StateToPassivity) + self.latency_ticks(Channel::PcToPlant);
        let port = self
            .port
            .with_loop_delay(u32::try_from(delay).unwrap_or(u32::MAX));
        let unit = PassivityUnit::new(port, spring).with_model(self.model.clone());
        if self.base_reference.is_moving() {
            unit.with_reference(self.base_reference.clone())
        } else {
            unit
        }
    }

    pub fn plant_unit(&self) -> PlantUnit {
        PlantUnit::new(
            self.model.clone(),
            self.initial.clone(),
            self.file.t_m_s,
            self.pc_every_period(),
        )
    }

    /// The receiving end of channel `c` with its configured impairment, on `clock`, for a
    /// receiver that polls every period.
    pub fn channel<T: Stamped>(&self, c: Channel, clock: Clock) -> ImpairedChannel<T> {
        self.channel_polled_every(c, clock, 1)
    }

    /// As [`Setup::channel`], for a receiver that polls every `periods` periods `T_m` (the base
    /// controller: `n`): its queue holds every message of that span.
    pub fn channel_polled_every<T: Stamped>(
        &self,
        c: Channel,
        clock: Clock,
        periods: u64,
    ) -> ImpairedChannel<T> {
        let imp = self.file.channels.get(c);
        ImpairedChannel::new(
            imp,
            c as u64,
            self.file.channels.seed,
            clock,
            self.queue_depth(c, periods),
        )
    }

    /// How many messages of `c` a receiver polling every `periods` periods must be able to
    /// queue: every one sent since its last poll plus every one still in flight.
    /// At most `impairment::MAX_BUFFER`: a slower receiver needs only the newest `latency + 2`
    /// of them, which validation keeps within that.
    pub fn queue_depth(&self, c: Channel, periods: u64) -> usize {
        ((self.latency_ticks(c) + periods + 2) as usize).min(impairment::MAX_BUFFER)
    }

    /// The longest a message of `c` can be in flight, in periods `T_m` (rounded up).
    pub fn latency_ticks(&self, c: Channel) -> u64 {
        (self.file.channels.get(c).max_latency_s() / self.file.t_m_s - 1e-9)
            .ceil()
            .max(0.0) as u64
    }

    /// The plant's input watchdog: an input is stale after `stale_periods` (the base:
    /// `base_stale_periods`) of its sender's periods without a fresh message, plus the longest
    /// the channels before it can hold the first message back (a delayed state delays the
    /// first command too).
    pub fn input_guard(&self) -> InputGuard {
        let n = u64::from(self.file.watchdog.stale_periods);
        let n_b = u64::from(self.file.watchdog.base_stale_periods);
        let lat = |c| self.latency_ticks(c);
        let r = u64::from(self.ratio);
        let arm = n + lat(Channel::StateToArm) + lat(Channel::ArmToPlant);
        // The first base command waits for the first update tick after its state arrives.
        let base = n_b * r + lat(Channel::StateToBase).div_ceil(r) * r + lat(Channel::BaseToPlant);
        let pc = n + lat(Channel::StateToPassivity) + lat(Channel::PcToPlant);
        InputGuard::new(
            self.file.watchdog.safe_state,
            [Some(arm), Some(base), self.pc_every_period().then_some(pc)],
        )
    }
}
