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
//!
//! It must not know transport or the control laws: plain data, with the `ZeroCopySend` trait only.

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
        #[cfg(test)]
        impl $t {
            /// Offset and size of each field, in declaration order (the layout test).
            pub(crate) fn fields(&self) -> Vec<(usize, usize)> {
                let $t { $($f),* } = self;
                vec![$((core::mem::offset_of!($t, $f), core::mem::size_of_val($f))),*]
            }
        }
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

/// The most joints a message carries. The messages stay fixed-size (zero-copy shared memory),
/// so they have room for this many and say how many are used (`n_joints`); the scenario loader
/// refuses a robot with more, and every reader uses the first `n_joints` entries only.
pub const MAX_JOINTS: usize = 16;

/// `n` as a joint count, clamped to `0..=MAX_JOINTS` (a corrupted count indexes nothing past
/// the arrays).
pub fn joint_count(n: u64) -> usize {
    usize::try_from(n).map_or(MAX_JOINTS, |n| n.min(MAX_JOINTS))
}

/// `values` in a message's joint array: the first `values.len()` entries, zeros after; more
/// than [`MAX_JOINTS`] values are cut to the capacity.
pub fn joint_array(values: &[f64]) -> [f64; MAX_JOINTS] {
    let mut a = [0.0; MAX_JOINTS];
    for (a, v) in a.iter_mut().zip(values) {
        *a = *v;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

    /// iceoryx2 pairs publishers and subscribers by this name: it must stay the type's path,
    /// whichever crate implements the trait, or nodes built apart would not connect.
    /// What `#[repr(C)]` guarantees and the shared memory relies on: the fields in declaration
    /// order, without gaps but `Supervision`'s padding after its `u32`.
    #[test]
    fn messages_lie_in_declaration_order() {
        fn check<T: Default>(fields: fn(&T) -> Vec<(usize, usize)>, padding: usize) {
            let f = fields(&T::default());
            assert_eq!(f[0].0, 0);
            assert!(f.windows(2).all(|w| w[0].0 + w[0].1 <= w[1].0));
            let sum: usize = f.iter().map(|(_, size)| size).sum();
            assert_eq!(sum + padding, core::mem::size_of::<T>());
        }
        check(PlantState::fields, 0);
        check(ArmCommand::fields, 0);
        check(BaseCommand::fields, 0);
        check(PcCommand::fields, 0);
        check(Supervision::fields, 4);
    }

    #[test]
    fn a_unit_quaternion_is_kept_bit_for_bit_and_others_are_normalised() {
        let q = nalgebra::UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
        let c = q.coords;
        let back = PlantState {
            base_quat: [c.w, c.x, c.y, c.z],
            ..Default::default()
        }
        .base_orientation();
        assert_eq!(back.coords, q.coords);
        let scaled = PlantState {
            base_quat: [2.0 * c.w, 2.0 * c.x, 2.0 * c.y, 2.0 * c.z],
            ..Default::default()
        }
        .base_orientation();
        assert!((scaled.coords - q.coords).norm() < 1e-15);
        assert!((scaled.norm() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn joint_counts_are_clamped_to_the_capacity_and_arrays_padded_with_zeros() {
        assert_eq!(joint_count(0), 0);
        assert_eq!(joint_count(7), 7);
        assert_eq!(joint_count(MAX_JOINTS as u64), MAX_JOINTS);
        assert_eq!(joint_count(MAX_JOINTS as u64 + 1), MAX_JOINTS);
        assert_eq!(joint_count(u64::MAX), MAX_JOINTS);
        let a = joint_array(&[1.0, 2.0, 3.0]);
        assert_eq!(a[..4], [1.0, 2.0, 3.0, 0.0]);
        assert!(a[3..].iter().all(|x| *x == 0.0));
        assert_eq!(joint_array(&[5.0; 20]), [5.0; MAX_JOINTS]);
        let s = PlantState {
            n_joints: 3,
            q: a,
            dq: joint_array(&[4.0, 5.0, 6.0]),
            ..Default::default()
        };
        assert_eq!(s.joint_q(), [1.0, 2.0, 3.0]);
        assert_eq!(s.joint_dq(), [4.0, 5.0, 6.0]);
        // A corrupted count reads the whole capacity, never past it.
        let c = ArmCommand {
            n_joints: 1_000,
            ..Default::default()
        };
        assert_eq!(c.joint_tau().len(), MAX_JOINTS);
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
