//! Scenario files: one TOML file holds every gain, period, initial error, delay and option of a
//! run, so that the in-process simulation and each of the four nodes build exactly the same
//! controllers from it.
//!
//! [`ScenarioFile`] is the file as written (every key documented there); [`Setup`] is the
//! validated scenario with what follows from it: the robot model, the initial state, the
//! desired poses and the units (the per-tick node logic) ready to run.

mod error;
mod file;
mod setup;

pub use error::ScenarioError;
pub use file::{Delays, Initial, Record, ScenarioFile, VerdictRule};
pub use setup::{MAX_DELAY_PERIODS, MIN_T_M_S, Setup};
