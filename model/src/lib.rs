//! Rigid-body model of a manipulator on a floating base: eq. (1) and (2) of De Stefano et al.,
//! "An Energy-Based Approach for the Multi-Rate Control of a Manipulator on an Actuated Base".
//!
//! The layout follows Pinocchio: a [`Model`] (what the robot is, loaded from URDF) and a [`Data`]
//! (a preallocated workspace), and one file per algorithm:
//! [`forward_kinematics`], [`jacobians`] (eq. 2), [`crba`] (`H` of eq. 1), [`rnea`] and
//! [`nonlinear_effects`] (`c` of eq. 1), [`aba`] (forward dynamics), [`kinetic_energy`],
//! [`momentum`]. Frames, units and signs are fixed in [`conventions`].
//!
//! It must not know time, controllers or messages beyond the state conversion: the algorithms are
//! pure functions of the model, a configuration and a workspace.

pub mod aba;
pub mod conventions;
pub mod crba;
mod data;
pub mod energy;
mod error;
mod from_message;
pub mod jacobian;
pub mod kinematics;
mod model;
pub mod momentum;
pub mod rnea;
pub mod spatial;
mod urdf;

pub use aba::aba;
pub use conventions::Configuration;
pub use crba::crba;
pub use data::Data;
pub use energy::{kinetic_energy, potential_energy};
pub use error::ModelError;
pub use from_message::state_from_message;
pub use jacobian::{ee_twist, jacobians};
pub use kinematics::forward_kinematics;
pub use model::{AxisKind, Body, Frame, JointKind, Model};
pub use momentum::{center_of_mass, momentum};
pub use rnea::{nonlinear_effects, rnea};
pub use urdf::{BASE_LINK, BaseSpec, MOUNT_JOINT, ModelOptions, MountPose, PAPER_LINK_4};
