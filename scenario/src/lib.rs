//! Scenario files: one TOML file holds every gain, period, initial error, delay and option of a
//! run, so that the in-process simulation and each of the four nodes build exactly the same
//! controllers from it.
//!
//! [`ScenarioFile`] is the file as written (every key documented there); [`Setup`] is the
//! validated scenario with what follows from it: the robot model, the initial state, the
//! desired poses and the units (the per-tick node logic) ready to run.
//!
//! It must not know processes, transport or clocks: it reads and validates a file and builds the
//! units; who runs them is the runners' business.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod arm_gains;
mod arm_loop;
mod bridge_config;
mod channels;
mod desired_poses;
mod error;
mod file;
mod initial_state;
mod model_overrides;
mod mount;
mod overrides;
mod robot;
mod setup;
mod tracking;
mod validation;

pub use arm_loop::{ArmLoopReport, analyse as analyse_arm_loop};
pub use bridge_config::{BridgeConfig, LINK_DELAY_ENV, Prediction, StartTolerance};
pub use channels::{BASE_LINKS, CHANNEL_NAMES, Channel, Channels};
pub use error::{FieldError, ScenarioError};
pub use file::{
    DEFAULT_MCAP_MANTISSA_BITS, Initial, MCAP_EXACT_BITS, Record, ScenarioFile, VerdictRule,
    Watchdog,
};
pub use model_overrides::{LinkOverride, ModelOverrides, check_inertia};
pub use mount::Mount;
pub use overrides::Overrides;
pub use setup::Setup;
pub use tracking::Tracking;
pub use validation::MIN_T_M_S;
