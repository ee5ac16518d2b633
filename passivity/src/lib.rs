//! Time Domain Passivity on the base-controller port (De Stefano et al., Sec. III, eqs.
//! 17-22): a passivity observer (PO) and a passivity controller (PC, variable damper) per
//! degree of freedom of the port `(F_b, ẋ_b)`, run at the fast period `T_m`. Per-tick code
//! is allocation-free.
//!
//! # Conventions (fixed for the whole project)
//! - World = inertial frame; orientations are `UnitQuaternion<f64>` mapping body to world.
//! - Twist `ẋ_b = [v_com (3, world, m/s); ω (3, world, rad/s)]`; wrench
//!   `F_b = [f (3, world, N); n (3, world, N m, about the base CoM)]`; `F_b · ẋ_b` is power.
//! - Dofs are the six components `[x, y, z, rx, ry, rz]`, treated separately (eq. 18).
//!
//! # Sign (differs from eq. 19 as printed)
//! `F_b` is the wrench the base controller applies TO the base, so `F_b ẋ_b` is power the
//! controller DELIVERS. We count energy ABSORBED by the controller (+PC) side as positive:
//! `E_obs(k) = E_obs(k−1) − F_b(k) ẋ_b(k) T_m − F_pc,applied(k−1) ẋ_b(k−1) T_m`.
//! A damper controller never decreases `E_obs`; the port is passive while `E_obs ≥ −E(0)`
//! (eq. 17); the PC acts when `E_obs < −E(0)` (eq. 20). Eq. (19) as printed equals this if its
//! `F_b` is read as the force the base exerts on the controller. The PC term uses the PC force
//! that actually reached the actuators, so held (slow-rate) or capped PC forces are honestly
//! accounted for and any un-dissipated deficit is carried over. An optional
//! [`EnergySampling::Exact`] correlation (force held over the last period × the displacement
//! over it) books exactly the work a held force did, and an optional [`Budget::Spring`] bounds
//! what the port may deliver by what the base controller's spring holds ([`spring_budget`]).
//! The damper of eq. (20) is held to a fraction of its sampled stability edge, `β ≤ c · 2 M / T_m`
//! with `M` the base's apparent inertia from the mass matrix ([`damping_limit`],
//! [`BaseMobility`], `beta_limit`); `beta_limit = inf` is eq. (20) as printed.
//!
//! # Per-tick use (k = fast tick, n = T_b / T_m)
//! ```text
//! f_b     = base.tick(k, &base_input);                       // held F_b, no PC inside
//! out     = port.step(&PortSample { f_b, xdot_b, dx_b, f_pc_applied_prev, stored })?;
//! applied = f_pc at the fast rate, or sampled at update ticks and held (slow rate);
//! command base with f_b + applied;                            // eq. 22
//! applied_prev = applied;
//! ```
//! # Errors
//! Configuration errors name the field. At run time a non-finite input (or an energy that
//! would overflow) makes `step` return [`PassivityError`] and leaves the state untouched;
//! for finite inputs `f_pc` and `β` are always finite.
//!
//! It must not know processes, transport or the clock: it is handed each period's state and the
//! base command it sees (and, for the damping limit, the robot model to evaluate `H` at that
//! state); the node (`nodes::observer_ports`) and `sim` call it the same way.
#![cfg_attr(test, allow(clippy::unwrap_used))]

mod base_mobility;
mod config;
pub mod damping_limit;
mod energy_budget;
mod error;
mod passivity_controller;
mod passivity_observer;
mod passivity_unit;
mod pc_application;
mod port_passivity;
mod reference_flow;
mod spring_energy;

pub use base_mobility::BaseMobility;
pub use config::PassivityConfig;
pub use energy_budget::{Budget, spring_budget};
pub use error::{ConfigProblem, PassivityError};
pub use passivity_controller::{Deficit, PassivityController, PcDof};
pub use passivity_observer::{EnergySampling, PassivityObserver};
pub use passivity_unit::PassivityUnit;
pub use pc_application::PcApplication;
pub use port_passivity::{PcOutput, PortPassivity, PortSample};
pub use spring_energy::{BaseSpring, spring_energy_per_dof};
