//! The plant: the satellite and its arm integrated in time.
//!
//! [`RobotState`] holds configuration and generalized velocity in the conventions of
//! [`model::conventions`]; [`Rk4`] advances it by one fixed step with the generalized force held
//! constant over the step (the zero-order hold of every command the plant receives).
//!
//! It must not know controllers, processes or transport: it integrates under the generalized force
//! it is handed.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod dynamics_tool;
mod input_guard;
mod plant_unit;
mod rk4;
mod safe_state;
mod state;

pub use dynamics_tool::{DynamicsInput, parse_input, run_dynamics_tool};
pub use input_guard::{Input, InputGuard, SafeEvent, SafeReason};
pub use plant_unit::PlantUnit;
pub use rk4::Rk4;
pub use safe_state::{InvalidSafeState, SafeState};
pub use state::RobotState;
