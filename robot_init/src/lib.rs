//! `launcher init ROBOT.urdf --ee LINK ...`: a scenario for any arm on any base that runs as
//! written. The robot is loaded as the scenario will load it (`robot_source`), the start pose
//! is the most manipulable one found inside the joint limits (`start_pose`, `manipulability`),
//! the arm's stiffness comes from the operational-space inertia there (`arm_gains`, eq. 15),
//! the base's gains are the paper scenario's scaled to this base and `T_b` (`base_gains`,
//! eq. 16), the PC is the paper scenario's (eqs. 19-22), and the paths follow the scenario's
//! path rule (`robot_path`). `generate` puts it together and checks the file loads.
//!
//! It knows scenarios and the model, never a process or a clock; the launcher runs the
//! written file through `launcher sim`'s code.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod arm_gains;
mod base_flags;
mod base_gains;
mod base_input;
mod chosen_lines;
mod error;
mod generate;
mod manipulability;
mod regime;
mod robot_path;
mod robot_source;
mod scenario_writer;
pub mod start_pose;

pub use arm_gains::{
    ArmFrequencies, DEFAULT_WN_ANGULAR, DEFAULT_WN_LINEAR, arm_stiffness, floating_base_lambda,
};
pub use base_flags::{BaseFlags, triple};
pub use base_gains::{BaseGains, base_gains, invariants as base_loop_invariants};
pub use base_input::BaseInput;
pub use chosen_lines::chosen_lines;
pub use error::InitError;
pub use generate::{Generated, InitRequest, MARGIN_LIMIT, generate};
pub use manipulability::manipulability;
pub use model::MountPose;
pub use regime::Regime;
pub use robot_path::written_path;
pub use robot_source::{BaseBody, RobotSource, base_body};
pub use scenario_writer::{ArmAnalysis, MountTable, ScenarioPlan, scenario_text};
pub use start_pose::{StartPose, start_pose};
