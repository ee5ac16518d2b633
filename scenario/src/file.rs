//! The scenario file format. Keys carry their unit in their name (`_s`, `_m`, `_rad`, ...);
//! unknown keys are errors.

use crate::{Channels, ScenarioError};
use arm_ctrl::{ArmGainsConfig, PdGainsConfig};
use passivity::PassivityConfig;
use plant::SafeState;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One scenario, as written in TOML.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short name, used in figure titles and output folders.
    pub name: String,
    /// What the scenario shows, and why its numbers are what they are.
    #[serde(default)]
    pub description: String,
    /// URDF of the robot: with a floating root, or, with `[mount]`, the arm alone. A relative
    /// path is relative to the folder of the scenario file (not the working directory), an
    /// absolute one is taken as it is.
    pub robot: PathBuf,
    /// The base and the mount pose when `robot` is an arm alone (`crate::Mount`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mount: Option<crate::Mount>,
    /// End-effector link (default: the URDF's only leaf link).
    #[serde(default)]
    pub ee_link: Option<String>,
    /// Links of the URDF whose inertia is loaded although no rigid body has it (a principal
    /// moment above the sum of the other two); each is a warning at start. The paper scenarios
    /// list `lwr_link_4`, whose Table I inertia is such (README, "Scenario files").
    #[serde(default)]
    pub accept_nonphysical_inertia: Vec<String>,
    /// Joints of the URDF held at zero (rad, or m for a prismatic joint) and merged as fixed
    /// joints (`model::ModelOptions::locked_joints`): parts the controllers should not see as
    /// joints, such as the Franka Panda's two prismatic fingers. None by default: every
    /// revolute, continuous and prismatic joint of the URDF is a joint of the robot.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub locked_joints: Vec<String>,
    /// `[[model.link]]`: mass, centre of mass and inertia of bodies set on top of the URDF's
    /// (`crate::ModelOverrides`); none by default.
    #[serde(default, skip_serializing_if = "crate::ModelOverrides::is_empty")]
    pub model: crate::ModelOverrides,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Arm controller and passivity observer period `T_m` (s); also the plant's step.
    pub t_m_s: f64,
    /// Base controller period `T_b = n T_m` (s), `n` a positive integer.
    pub t_b_s: f64,
    pub initial: Initial,
    /// Cartesian PD of the end effector, eq. (8): `kp` (N/m x3, N m/rad x3) and either `kd`
    /// (N s/m x3, N m s/rad x3) or `damping_ratio` (`K_D` from the operational-space inertia),
    /// world axes.
    pub arm: ArmGainsConfig,
    /// PD of the base, eq. (9), same units.
    pub base: PdGainsConfig,
    /// Passivity observer and controller, eqs. (19)-(22).
    #[serde(default)]
    pub passivity: PassivityConfig,
    /// Impairments of the nine channels (delay, jitter, losses, outage), applied by the
    /// receivers on virtual time in simulation and lock-step, on wall time in real time.
    #[serde(default)]
    pub channels: Channels,
    #[serde(default)]
    pub watchdog: Watchdog,
    #[serde(default)]
    pub verdict: VerdictRule,
    #[serde(default)]
    pub record: Record,
    /// The hardware bridge and its emulator (`launcher run --plant bridge`): addresses,
    /// watchdogs, added link delay. Defaults on loopback.
    #[serde(default)]
    pub bridge: crate::BridgeConfig,
    /// Moving references for the end effector and the base (`crate::Tracking`); none: the
    /// paper's constant set-points.
    #[serde(default, skip_serializing_if = "crate::Tracking::is_empty")]
    pub tracking: crate::Tracking,
}

/// Initial state and initial errors. The desired poses are the initial poses moved by the
/// errors: `p_d = p(0) + dp`, `R_d = exp([dphi]x) R(0)` (world rotation vector), so the errors at
/// `t = 0` are exactly these (eqs. 3-6).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Joint angles (rad, m for a prismatic joint), one per actuated joint of the robot in the
    /// model's joint order (depth-first from the root, URDF order among siblings).
    pub q_rad: Vec<f64>,
    /// Joint rates (rad/s, m/s); empty (the default): all zero, else one per joint.
    #[serde(default)]
    pub dq_radps: Vec<f64>,
    /// Base centre of mass in world (m).
    #[serde(default)]
    pub base_pos_m: [f64; 3],
    /// Base orientation as roll, pitch, yaw about fixed world x, y, z (rad).
    #[serde(default)]
    pub base_rpy_rad: [f64; 3],
    #[serde(default)]
    pub base_vel_mps: [f64; 3],
    #[serde(default)]
    pub base_omega_radps: [f64; 3],
    /// Desired minus actual base position at t = 0 (m).
    pub base_pos_error_m: [f64; 3],
    /// Rotation (world rotation vector) from the actual to the desired base orientation (rad).
    pub base_rot_error_rad: [f64; 3],
    /// Desired minus actual end-effector position at t = 0 (m).
    pub ee_pos_error_m: [f64; 3],
    /// Rotation from the actual to the desired end-effector orientation (rad).
    pub ee_rot_error_rad: [f64; 3],
}

/// The watchdogs (`[watchdog]`): when an input counts as stale, and what the plant does then.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Watchdog {
    /// The arm's and the observer's commands (sent every `T_m`) are stale after this many
    /// periods `T_m` without a fresh message, on top of the channels' configured delay and
    /// jitter. 80 by default: a node stalled for 20 ms leaves the plant about 22 periods
    /// without its command (the stall, then its next period and the plant's), which must not
    /// latch, with 58 ms to spare for host stalls (this loaded 2-core VM has shown single
    /// stalls of 30 to 130 ms); a stall of 100 ms leaves at least 100 and always latches. A
    /// hold of that length is harmless in itself (`launcher sim` with 200 ms outages of the arm
    /// or the PC commands ends where it ends without them): the limit is there to catch a hung
    /// node. A node that dies is caught faster, by the launcher's supervision.
    pub stale_periods: u32,
    /// The base controller's command (sent every `T_b`) is stale after this many periods
    /// `T_b` without a fresh one (20: 10 s at 2 Hz), so that a lost message or a late update
    /// is held, not latched.
    pub base_stale_periods: u32,
    /// What replaces a stale or dead input (latched until the end of the run).
    pub safe_state: SafeState,
}

impl Default for Watchdog {
    fn default() -> Self {
        Self {
            stale_periods: 80,
            base_stale_periods: 20,
            safe_state: SafeState::default(),
        }
    }
}

/// How a run is judged (README, "Verdict"). Errors are the norms of the position error (m) and
/// of the rotation error angle (rad), for the base and for the end effector: four numbers.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct VerdictRule {
    /// Converged: every final error at most this fraction of its initial value.
    pub converged_ratio: f64,
    /// Diverged: some error grew past this multiple of its initial value.
    pub diverged_ratio: f64,
    /// Errors whose initial value is below these floors are judged against the floor.
    pub floor_pos_m: f64,
    pub floor_rot_rad: f64,
    /// "Final" error = the largest error over this last stretch of the run (s), so that an
    /// oscillation that happens to cross zero at the last period is not taken for convergence.
    pub settle_window_s: f64,
    /// Divergence guard: the run stops when a position error exceeds this (m) ...
    pub guard_pos_m: f64,
    /// ... or a joint rate or base angular rate exceeds this (rad/s), or anything is not finite.
    pub guard_rate_radps: f64,
}

impl Default for VerdictRule {
    fn default() -> Self {
        Self {
            converged_ratio: 0.01,
            diverged_ratio: 10.0,
            floor_pos_m: 1e-3,
            floor_rot_rad: 1e-3,
            settle_window_s: 5.0,
            guard_pos_m: 100.0,
            guard_rate_radps: 100.0,
        }
    }
}

/// What is written per period.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(deny_unknown_fields, default)]
pub struct Record {
    /// Write every `every`-th period to the CSV and the MCAP file (1 = every period).
    pub every: u32,
    /// Also write `recording.mcap` (Foxglove). It costs about 0.8 s of CPU (on a writer thread)
    /// per 60 s paper scenario; speed-critical runs can turn it off.
    pub mcap: bool,
    /// Explicit mantissa bits every double of `recording.mcap` (and of the live view) keeps,
    /// rounded to nearest: [`MCAP_EXACT_BITS`] keeps them all. The default drops the lowest
    /// three bytes, which are the round-off noise of a smooth trajectory at 1 kHz and half of
    /// the file's size, for a relative error of at most 2^-29 (1.9e-9: 2 nm in a metre);
    /// `recording.csv` stays exact (README, "The MCAP file's size").
    pub mcap_mantissa_bits: u32,
}

/// The mantissa bits of an f64 (IEEE 754 binary64, without the implicit leading one).
pub const MCAP_EXACT_BITS: u32 = 52;

/// `[record] mcap_mantissa_bits` when the file does not say.
pub const DEFAULT_MCAP_MANTISSA_BITS: u32 = 28;

impl Default for Record {
    fn default() -> Self {
        Self {
            every: 1,
            mcap: true,
            mcap_mantissa_bits: DEFAULT_MCAP_MANTISSA_BITS,
        }
    }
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
