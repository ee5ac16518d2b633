//! Reference trajectories for the tracking case (the paper's "future works"): per target (the
//! base's centre of mass, the end effector) a pose that moves with time, with its velocity and
//! acceleration given consistently, so that the controllers' damping and feed-forward terms and
//! the passivity observer all see the same reference.
//!
//! # Conventions
//! - World = inertial frame. A trajectory is a *motion* relative to the target's set-point at
//!   `t = 0` (the scenario's desired pose `p_d(0)`, `R_d(0)`): `p_ref(t) = p_d(0) + Δp(t)`,
//!   `R_ref(t) = Q(t) R_d(0)` with `Q(t)` a rotation about world axes. All vectors are world
//!   coordinates: `v = ṗ`, `a = p̈`, `ω` the world angular velocity of `R_ref`
//!   (`Ṙ_ref = [ω]× R_ref`), `α = ω̇`.
//! - Orientation lives on SO(3): every kind rotates by the exponential map of a world rotation
//!   vector (`exp([s φ]×)`), never by interpolating Euler angles.
//! - Before its start a trajectory holds `Δp = 0`, `Q = I`; after its end it holds its last
//!   pose at rest. Velocity is continuous everywhere: the kinds whose construction could make
//!   it jump refuse those parameters ([`TrajectoryError`]).
//!
//! Evaluation ([`Reference::sample`]) is allocation-free; only construction allocates.
//!
//! It must not know controllers or transport: a reference is sampled at a time and returns a pose,
//! twist and acceleration.
#![cfg_attr(test, allow(clippy::unwrap_used))]

mod circle;
mod config;
mod error;
mod min_jerk;
mod motion;
mod profile;
mod reference;
mod slew;
mod waypoints;

pub use circle::Circle;
pub use config::{
    CircleConfig, MinJerkConfig, SlewConfig, TrajectoryConfig, WaypointConfig, WaypointsConfig,
};
pub use error::TrajectoryError;
pub use min_jerk::MinJerk;
pub use motion::Motion;
pub use profile::MinJerkProfile;
pub use reference::{RefSample, Reference, Trajectory};
pub use slew::Slew;
pub use waypoints::Waypoints;

#[cfg(test)]
pub(crate) mod finite_difference;
