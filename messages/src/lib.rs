//! The messages of the control stack, one file each.
//!
//! Every message is `#[repr(C)]`, `Copy` and of fixed size (arrays, no heap), so that the same
//! value is a zero-copy shared-memory payload between processes and a plain struct in the
//! in-process simulation. Units and frames are those of `model::conventions`: world frame,
//! SI units, wrenches `[force (N); torque (N m)]` at the base centre of mass, twists
//! `[linear; angular]`, quaternions `[w, x, y, z]`.
//!
//! Every message carries `tick`, the fast period (`T_m`) in which it was published, and
//! `state_tick`, the tick of the plant state it was computed from, so a receiver can measure
//! its age and the state-to-command latency ([`Stamped`]).

mod arm_command;
mod base_actuation;
mod base_command;
mod pc_command;
mod plant_state;
mod stamped;
mod supervision;

pub use arm_command::ArmCommand;
pub use base_actuation::{BaseActuation, base_actuation};
pub use base_command::BaseCommand;
pub use pc_command::PcCommand;
pub use plant_state::PlantState;
pub use stamped::Stamped;
pub use supervision::Supervision;

/// Joints of the arm the stack is built for (the LWR of the paper). The model crate loads any
/// tree; the messages are fixed-size, so the nodes check the model against this.
pub const ARM_DOF: usize = 7;
