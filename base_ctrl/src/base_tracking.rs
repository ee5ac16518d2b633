//! Eq. (16) for a moving base reference (the tracking case).
//!
//! # Law
//! `F_b(k_b) = K_Pb Δx_b(k_b) + K_Db (ẋ_b,ref(k_b) − ẋ_b(k_b)) + J_bᵀ(k_b) F_m(k_b)`, world,
//! at the base CoM, with `Δx_b` the pose error (eqs. 3, 4, 6) against the reference at the
//! update tick's state time `t(k_b)`. The reference is sampled with everything else at `T_b`
//! and so held by the same zero-order hold: between updates the command does not follow the
//! reference, exactly as it does not follow the measured state.
//!
//! # Derivation
//! Eq. (9)'s damper acts on the base's velocity relative to its reference, so that it brakes
//! the tracking error, not the commanded motion (with `K_Db ẋ_b` alone a slew at rate `ω_ref`
//! lags by `K_Pb⁻¹ K_Db ω_ref`: 12 mrad on the slew scenario's peak rate with its gains). In
//! continuous time the proof of Proposition 1 carries over in error coordinates: with
//! `W = ½ (ẋᵀ H ẋ) + ½ Δx_mᵀ K_Pm Δx_m + ½ Δx_bᵀ K_Pb Δx_b`,
//! `Ẇ = −ė_bᵀ K_Db ė_b − ė_mᵀ K_Dm ė_m + ẋ_b,refᵀ F_pd,b + ẋ_m,refᵀ F_m − ė_mᵀ Λ₀ ẍ_m,ref`
//! (`ė = ẋ_ref − ẋ`, `F_pd,b = F_b − J_bᵀ F_m`): dissipative except for the power the moving
//! references put in, which is what the passivity layer must not book as the loop's
//! (`passivity::PassivityUnit::with_reference`). The coupling term `J_bᵀ F_m` is eq. (16)'s.
//!
//! # No feed-forward
//! Unlike the arm's, this law has no acceleration feed-forward: the inertia the base's wrench
//! meets depends on what the arm does meanwhile (holding the end effector in world, or
//! riding along), and a model term would be one more term held over `T_b`. On the slew
//! scenario (10 deg in 20 s, peak `α_ref` 2.6 mrad/s²) the missing `I α_ref` is about
//! 0.1 N m, i.e. about 1 mrad of spring deflection at `K_Pb` = 100 N m/rad.

use crate::base_controller::BaseOutput;
use crate::base_jacobian::base_jacobian_transpose_wrench;
use crate::base_pd::base_pd;
use crate::{BaseInput, PdGains, pose_error};
use trajectory::Reference;

/// `F_b` of the module docs for the reference sampled at `t_s`.
pub fn eq16_tracking(
    gains: &PdGains,
    reference: &Reference,
    t_s: f64,
    input: &BaseInput,
) -> BaseOutput {
    let r = reference.sample(t_s);
    let dx_b = pose_error(
        &r.position,
        &r.orientation,
        &input.position,
        &input.orientation,
    );
    let rel = input.ee_position - input.position;
    let jb_t_fm = base_jacobian_transpose_wrench(&rel, &input.f_m);
    // −K_D (ẋ − ẋ_ref) = K_D (ẋ_ref − ẋ).
    let f_b = base_pd(
        gains.kp(),
        gains.kd(),
        &dx_b,
        &(input.twist - r.twist),
        &jb_t_fm,
    );
    BaseOutput { f_b, dx_b, jb_t_fm }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3, Vector6};
    use trajectory::{MinJerkProfile, Slew, Trajectory};

    #[test]
    fn hand_values_on_a_slew() {
        let g = PdGains::from_diagonal(
            &[10.0, 10.0, 10.0, 5.0, 5.0, 5.0],
            &[2.0, 2.0, 2.0, 1.0, 1.0, 1.0],
        )
        .unwrap();
        let reference = Reference {
            position: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
            trajectory: Some(Trajectory::Slew(Slew {
                profile: MinJerkProfile {
                    start_s: 0.0,
                    duration_s: 2.0,
                },
                axis: Vector3::z_axis(),
                angle: 0.4,
            })),
        };
        // At t = 1 s the reference is at 0.2 rad about z turning at 0.4 * 1.875 / 2 = 0.375
        // rad/s; the base sits at identity turning at 0.1 rad/s: F_b.rz = 5 sin(0.2) + 1 (0.375 - 0.1).
        let input = BaseInput {
            position: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
            twist: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.1),
            ee_position: Vector3::new(0.0, 0.0, 1.0),
            f_m: Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        };
        let out = eq16_tracking(&g, &reference, 1.0, &input);
        let want = Vector6::new(1.0, 0.0, 0.0, 0.0, 1.0, 5.0 * 0.2f64.sin() + 0.275);
        assert!((out.f_b - want).amax() < 1e-14, "{}", out.f_b);
        // A reference at rest is eq. (16).
        let at_rest = Reference::constant(Vector3::zeros(), UnitQuaternion::identity());
        let c =
            crate::BaseController::new(g, Vector3::zeros(), UnitQuaternion::identity(), 1).unwrap();
        let reg = c.compute(&input);
        let trk = eq16_tracking(&g, &at_rest, 1.0, &input);
        assert!((reg.f_b - trk.f_b).amax() < 1e-15);
    }
}
