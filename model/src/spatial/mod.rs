//! Spatial (6-D) vector algebra after Featherstone, "Rigid Body Dynamics Algorithms" (2008).
//!
//! Every spatial quantity is expressed in some body frame and keeps its angular and linear
//! parts in named fields, so the `[angular; linear]` ordering of Featherstone and the
//! `[linear; angular]` ordering of the paper can never be mixed up silently. The 6-vector
//! form (`to_vector`) uses Featherstone's `[angular; linear]` order and is only used inside the
//! articulated-body algorithm.

mod force;
mod inertia;
mod motion;
mod se3;
mod skew;

pub use force::Force;
pub use inertia::Inertia;
pub use motion::Motion;
pub use se3::Se3;
pub use skew::{skew, skew_squared};
