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

/// The shared-memory payload contract, trait and derive, from iceoryx2's two small crates
/// rather than the whole of iceoryx2 (so that the control laws build no shared-memory code).
/// The derive's output names the trait `ZeroCopySend` without a path; one `use` of this module
/// brings both the derive (macro namespace) and the trait (type namespace) under that name.
mod zero_copy_send {
    pub use iceoryx2_bb_derive_macros::ZeroCopySend;
    pub use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;
}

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

#[cfg(test)]
mod tests {
    use super::*;
    use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

    /// iceoryx2 pairs publishers and subscribers by this name: it must stay the type's path,
    /// whichever crate provides the derive, or nodes built apart would not connect.
    #[test]
    fn payload_type_names_are_the_type_paths() {
        fn name<T: ZeroCopySend>() -> &'static str {
            // SAFETY: only reads the name; every message is #[repr(C)] (checked by the derive).
            unsafe { <T as ZeroCopySend>::type_name() }
        }
        assert_eq!(name::<PlantState>(), "messages::plant_state::PlantState");
        assert_eq!(name::<ArmCommand>(), "messages::arm_command::ArmCommand");
        assert_eq!(name::<BaseCommand>(), "messages::base_command::BaseCommand");
        assert_eq!(name::<PcCommand>(), "messages::pc_command::PcCommand");
        assert_eq!(name::<Supervision>(), "messages::supervision::Supervision");
    }
}
