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

/// The shared-memory payload contract: iceoryx2's `ZeroCopySend` trait, from its one small
/// trait crate (no dependency of its own) rather than the whole of iceoryx2 or its derive
/// macro, so that the control laws build no shared-memory code and no iceoryx2 proc-macro.
///
/// `zero_copy_send!(Type { every, field })` implements the trait and makes the derive's checks:
/// every field is `ZeroCopySend` itself (plain numbers and arrays of them), and every field is
/// listed (a destructuring without `..`), so a field added later cannot escape the check. The
/// third condition, `#[repr(C)]`, is on each message's definition next to the invocation, and
/// the layout test below checks that the fields lie in declaration order without gaps.
macro_rules! zero_copy_send {
    ($t:ident { $($f:ident),* $(,)? }) => {
        // SAFETY: `$t` is `#[repr(C)]` (its definition, above the invocation), fixed-size and
        // self-contained: every field is a number or an array of numbers (checked below), no
        // pointer, reference, index or handle.
        unsafe impl iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend for $t {}
        // Compiled, never called: the type checks are the point.
        #[allow(dead_code)]
        const _: () = {
            fn field<T: iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend>(_: &T) {}
            fn every_field_is_zero_copy_send(v: &$t) {
                let $t { $($f),* } = v;
                $( field($f); )*
            }
        };
    };
}
pub(crate) use zero_copy_send;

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
    /// whichever crate implements the trait, or nodes built apart would not connect.
    /// What `#[repr(C)]` guarantees and the shared memory relies on: the fields in declaration
    /// order, without gaps (every field is 8-byte aligned but `Supervision::dead`, which is
    /// followed by its padding to `stamp_ns`).
    #[test]
    fn messages_lie_in_declaration_order() {
        use core::mem::{offset_of, size_of};
        macro_rules! in_order {
            ($t:ident { $($f:ident),* }) => {{
                let offsets = [$(offset_of!($t, $f)),*];
                assert!(offsets.windows(2).all(|w| w[0] < w[1]), "{}: {offsets:?}", stringify!($t));
                assert_eq!(offsets[0], 0);
                size_of::<$t>()
            }};
        }
        assert_eq!(
            in_order!(PlantState {
                tick,
                stamp_ns,
                t_s,
                base_pos,
                base_quat,
                q,
                base_vel,
                base_omega,
                dq,
                pc_applied
            }),
            8 * (3 + 3 + 4 + 7 + 3 + 3 + 7 + 6)
        );
        assert_eq!(
            in_order!(ArmCommand {
                tick,
                state_tick,
                stamp_ns,
                state_stamp_ns,
                tau,
                f_m,
                ee_pos
            }),
            8 * (4 + ARM_DOF + 6 + 3)
        );
        assert_eq!(
            in_order!(BaseCommand {
                tick,
                state_tick,
                stamp_ns,
                f_b,
                f_pc
            }),
            8 * (3 + 12)
        );
        assert_eq!(
            in_order!(PcCommand {
                tick,
                state_tick,
                stamp_ns,
                f_pc,
                e_obs,
                beta
            }),
            8 * (3 + 18)
        );
        assert_eq!(in_order!(Supervision { dead, stamp_ns }), 16);
    }

    #[test]
    fn payload_type_names_are_the_type_paths() {
        fn name<T: ZeroCopySend>() -> &'static str {
            // SAFETY: only reads the name.
            unsafe { <T as ZeroCopySend>::type_name() }
        }
        assert_eq!(name::<PlantState>(), "messages::plant_state::PlantState");
        assert_eq!(name::<ArmCommand>(), "messages::arm_command::ArmCommand");
        assert_eq!(name::<BaseCommand>(), "messages::base_command::BaseCommand");
        assert_eq!(name::<PcCommand>(), "messages::pc_command::PcCommand");
        assert_eq!(name::<Supervision>(), "messages::supervision::Supervision");
    }
}
