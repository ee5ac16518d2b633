//! The schedule of a run, declared once as data and read by every runner.
//!
//! * [`NodeId`]: the four units of the paper by one name each, with what follows from it (the
//!   wake-up event, the supervision bit, the id it answers the plant with).
//! * [`UnitDecl`]: what a unit declares, as a copper-rs task or a Drake periodic system does: its
//!   period (in base periods `T_m`), its phase on the real-time grid, and the units whose output
//!   of the same period it needs.
//! * [`Schedule`]: derived from the declarations, for each period `k`: which units compute and
//!   in which order (the in-process runner), who wakes whom and whom the plant waits for (the
//!   lock-step runner).
//!
//! No dependency on messages, transport or processes: the same data drives `launcher sim`, the
//! lock-step processes and the real-time processes.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod node_id;
mod period_plan;
mod unit_decl;

pub use node_id::NodeId;
pub use period_plan::{PeriodPlan, Schedule, ScheduleError};
pub use unit_decl::{UnitDecl, paper_units};
