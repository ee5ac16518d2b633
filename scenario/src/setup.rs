//! A validated scenario and the units it builds.

use crate::Channel;
use crate::arm_gains::{ArmGainsError, arm_gains};
use crate::{ScenarioError, ScenarioFile};
use arm_ctrl::{ArmController, ArmUnit};
use base_ctrl::{BaseController, BaseUnit, rate_ratio};
use impairment::{Clock, ImpairedChannel};
use messages::ARM_DOF;
use messages::Stamped;
use model::{Data, Model, ModelOptions, forward_kinematics};
use nalgebra::{DVector, UnitQuaternion, Vector3};
use passivity::{BaseSpring, PassivityUnit, PcApplication, PortPassivity};
use plant::{InputGuard, PlantState, PlantUnit};
use std::path::{Path, PathBuf};

/// A scenario checked in full, with its robot loaded and its set-points computed.
#[derive(Clone, Debug)]
pub struct Setup {
    pub file: ScenarioFile,
    /// The scenario file (for messages and for resolving `robot`).
    pub path: PathBuf,
    pub model: Model,
    /// `n = T_b / T_m`.
    pub ratio: u32,
    /// Number of fast periods to run.
    pub ticks: u64,
    pub initial: PlantState,
    pub base_desired: (Vector3<f64>, UnitQuaternion<f64>),
    pub ee_desired: (Vector3<f64>, UnitQuaternion<f64>),
    /// The controllers as configured, built once here so that building them is the check.
    arm: ArmController,
    base: BaseController,
    port: PortPassivity,
}

/// The shortest fast period accepted (s).
pub const MIN_T_M_S: f64 = 1e-6;

fn finite(path: &Path, key: &str, v: &[f64]) -> Result<(), ScenarioError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(invalid(
            path,
            &format!("{key}[{i}]"),
            format!("must be finite, got {}", v[i]),
        )),
    }
}

fn invalid(path: &Path, key: &str, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        path: path.to_path_buf(),
        key: key.to_string(),
        message: message.into(),
    }
}

/// `field` or `field[i]` as reported by a library, prefixed with its table.
fn prefixed(table: &str, message: String) -> (String, String) {
    // Library errors read "`field` must ..." ; pull the field out so the key is complete.
    if let Some(rest) = message.strip_prefix('`')
        && let Some(end) = rest.find('`')
    {
        let key = format!("{table}.{}", &rest[..end]);
        let what = rest[end + 1..].trim_start().to_string();
        return (key, what);
    }
    (table.to_string(), message)
}

impl ScenarioFile {
    /// Parses scenario text; `path` names the file in errors.
    pub fn parse(text: &str, path: &Path) -> Result<ScenarioFile, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })
    }
}

impl Setup {
    /// Reads, parses and validates a scenario file, and loads its robot.
    pub fn load(path: impl AsRef<Path>) -> Result<Setup, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Setup::new(ScenarioFile::parse(&text, path)?, path)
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
        Setup::new(file, path)
    }

    /// Validates a parsed scenario; `path` is where it came from (the robot is found relative
    /// to it).
    pub fn new(file: ScenarioFile, path: &Path) -> Result<Setup, ScenarioError> {
        let p = path;
        for (key, v) in [
            ("duration_s", file.duration_s),
            ("t_m_s", file.t_m_s),
            ("t_b_s", file.t_b_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(
                    p,
                    key,
                    format!("must be a positive number of seconds, got {v}"),
                ));
            }
        }
        // The nodes keep time in whole nanoseconds (a period of 0 ns would divide by zero) and
        // no clock of this kind of machine ticks faster than a microsecond.
        if file.t_m_s < MIN_T_M_S {
            return Err(invalid(
                p,
                "t_m_s",
                format!("must be at least {MIN_T_M_S} s (1 us), got {}", file.t_m_s),
            ));
        }
        let ratio = rate_ratio(file.t_m_s, file.t_b_s).map_err(|e| {
            invalid(
                p,
                "t_b_s",
                format!("{e} (t_m_s = {}, t_b_s = {})", file.t_m_s, file.t_b_s),
            )
        })?;
        let ticks = (file.duration_s / file.t_m_s).round();
        if !(1.0..=1e10).contains(&ticks) {
            return Err(invalid(
                p,
                "duration_s",
                format!("gives {ticks} periods of t_m_s; need 1 to 1e10"),
            ));
        }
        let gains = |table: &str, g: &arm_ctrl::PdGainsConfig| {
            g.to_gains().map_err(|e| {
                let (key, what) = prefixed(table, e.to_string());
                invalid(p, &key, what)
            })
        };
        // Checked here, made once the robot is loaded (a damping ratio needs its inertia).
        file.arm.damping().map_err(|e| {
            let (key, what) = prefixed("arm", e.to_string());
            invalid(p, &key, what)
        })?;
        let base_gains = gains("base", &file.base)?;
        let passivity_error = |e: passivity::PassivityError| {
            let (key, what) = prefixed("passivity", e.to_string());
            invalid(p, &key, what)
        };
        file.passivity.validate().map_err(passivity_error)?;
        let port = PortPassivity::new(&file.passivity, file.t_m_s).map_err(passivity_error)?;
        let ini = &file.initial;
        for (key, v) in [
            ("initial.q_rad", &ini.q_rad[..]),
            ("initial.dq_radps", &ini.dq_radps),
            ("initial.base_pos_m", &ini.base_pos_m),
            ("initial.base_rpy_rad", &ini.base_rpy_rad),
            ("initial.base_vel_mps", &ini.base_vel_mps),
            ("initial.base_omega_radps", &ini.base_omega_radps),
            ("initial.base_pos_error_m", &ini.base_pos_error_m),
            ("initial.base_rot_error_rad", &ini.base_rot_error_rad),
            ("initial.ee_pos_error_m", &ini.ee_pos_error_m),
            ("initial.ee_rot_error_rad", &ini.ee_rot_error_rad),
        ] {
            finite(p, key, v)?;
        }
        for (key, v) in [
            ("initial.base_rot_error_rad", &ini.base_rot_error_rad),
            ("initial.ee_rot_error_rad", &ini.ee_rot_error_rad),
        ] {
            let angle = Vector3::from(*v).norm();
            if angle >= std::f64::consts::PI {
                return Err(invalid(
                    p,
                    key,
                    format!("rotation angle {angle} rad must be below pi"),
                ));
            }
        }
        let v = &file.verdict;
        for (key, x) in [
            ("verdict.converged_ratio", v.converged_ratio),
            ("verdict.diverged_ratio", v.diverged_ratio),
            ("verdict.floor_pos_m", v.floor_pos_m),
            ("verdict.floor_rot_rad", v.floor_rot_rad),
            ("verdict.settle_window_s", v.settle_window_s),
            ("verdict.guard_pos_m", v.guard_pos_m),
            ("verdict.guard_rate_radps", v.guard_rate_radps),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(invalid(
                    p,
                    key,
                    format!("must be a positive finite number, got {x}"),
                ));
            }
        }
        if v.converged_ratio >= 1.0 || v.diverged_ratio <= 1.0 {
            return Err(invalid(
                p,
                "verdict",
                "need converged_ratio < 1 < diverged_ratio",
            ));
        }
        for name in crate::CHANNEL_NAMES {
            let mut channels = file.channels;
            if let Some(imp) = channels.by_name_mut(name) {
                imp.validate().map_err(|e| {
                    let (key, what) = prefixed(&format!("channels.{name}"), e);
                    invalid(p, &key, what)
                })?;
                // Each receiver queues what a channel holds back, allocated up front.
                let periods = (imp.max_latency_s() / file.t_m_s).ceil();
                let most = (impairment::MAX_BUFFER - 2) as f64;
                if periods > most {
                    return Err(invalid(
                        p,
                        &format!("channels.{name}.delay_s"),
                        format!(
                            "delay_s + jitter_s = {} s is {periods} periods of t_m_s; at most {most}",
                            imp.max_latency_s()
                        ),
                    ));
                }
            }
        }
        if file.watchdog.stale_periods == 0 {
            return Err(invalid(p, "watchdog.stale_periods", "must be at least 1"));
        }
        if file.watchdog.base_stale_periods == 0 {
            return Err(invalid(
                p,
                "watchdog.base_stale_periods",
                "must be at least 1",
            ));
        }
        file.watchdog.safe_state.validate().map_err(|e| {
            let (key, what) = prefixed("watchdog.safe_state", e);
            invalid(p, &key, what)
        })?;
        if file.record.every == 0 {
            return Err(invalid(p, "record.every", "must be at least 1"));
        }
        file.bridge.validate(file.t_m_s).map_err(|e| {
            let (key, what) = prefixed("bridge", e);
            invalid(p, &key, what)
        })?;

        let robot = p.parent().unwrap_or(Path::new(".")).join(&file.robot);
        let options = ModelOptions {
            ee_link: file.ee_link.clone(),
            accept_nonphysical_inertia: file.accept_nonphysical_inertia.clone(),
            ..Default::default()
        };
        let model =
            Model::from_urdf_file(&robot, &options).map_err(|error| ScenarioError::Robot {
                path: p.to_path_buf(),
                error,
            })?;
        if model.nj() != ARM_DOF {
            return Err(invalid(
                p,
                "robot",
                format!(
                    "{} has {} joints; the stack's messages are built for {ARM_DOF}",
                    robot.display(),
                    model.nj()
                ),
            ));
        }

        let mut initial = PlantState::rest(&model);
        initial.cfg.base_pos = Vector3::from(ini.base_pos_m);
        let [roll, pitch, yaw] = ini.base_rpy_rad;
        initial.cfg.base_quat = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
        initial.cfg.q = DVector::from_column_slice(&ini.q_rad);
        initial
            .nu
            .fixed_rows_mut::<3>(0)
            .copy_from_slice(&ini.base_vel_mps);
        initial
            .nu
            .fixed_rows_mut::<3>(3)
            .copy_from_slice(&ini.base_omega_radps);
        initial
            .nu
            .rows_mut(6, ARM_DOF)
            .copy_from_slice(&ini.dq_radps);

        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &initial.cfg);
        let ee_q = UnitQuaternion::from_rotation_matrix(
            &nalgebra::Rotation3::from_matrix_unchecked(data.ee.rotation),
        );
        let base_desired = (
            initial.cfg.base_pos + Vector3::from(ini.base_pos_error_m),
            UnitQuaternion::from_scaled_axis(Vector3::from(ini.base_rot_error_rad))
                * initial.cfg.base_quat,
        );
        let ee_desired = (
            data.ee.translation + Vector3::from(ini.ee_pos_error_m),
            UnitQuaternion::from_scaled_axis(Vector3::from(ini.ee_rot_error_rad)) * ee_q,
        );
        let arm_gains = arm_gains(&file.arm, &model, &initial.cfg).map_err(|e| match e {
            ArmGainsError::Param(e) => {
                let (key, what) = prefixed("arm", e.to_string());
                invalid(p, &key, what)
            }
            ArmGainsError::Singular(e) => invalid(
                p,
                "arm.damping_ratio",
                format!("{e} at the initial configuration `initial.q_rad`"),
            ),
        })?;
        let arm = ArmController::new(arm_gains, ee_desired.0, ee_desired.1);
        let base = BaseController::new(base_gains, base_desired.0, base_desired.1, ratio)
            .map_err(|e| invalid(p, "t_b_s", e.to_string()))?;
        Ok(Setup {
            arm,
            base,
            port,
            file,
            path: p.to_path_buf(),
            model,
            ratio,
            ticks: ticks as u64,
            initial,
            base_desired,
            ee_desired,
        })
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
        ArmUnit::new(self.model.clone(), self.arm)
    }

    pub fn base_unit(&self) -> BaseUnit {
        BaseUnit::new(
            self.base,
            self.file.passivity.enabled && !self.pc_every_period(),
        )
    }

    /// The observer and PC, with the base controller's spring (stiffness and set-point) for
    /// `budget = "spring"`.
    pub fn passivity_unit(&self) -> PassivityUnit {
        let kp = self.base.gains().kp();
        let spring = BaseSpring {
            kp: std::array::from_fn(|i| kp[(i, i)]),
            position: self.base_desired.0,
            orientation: self.base_desired.1,
        };
        PassivityUnit::new(self.port, spring)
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
