//! The arm's stiffness `K_Pm` of eq. (15) from the end effector's operational-space inertia
//! at the start pose, `Λ = (J H⁻¹ Jᵀ)⁻¹` with `J = [J_b J_m]` (eq. 2, the base floating: the
//! inertia the arm's PD pushes against in orbit).
//!
//! `K_Pm = diag(k_lin, k_lin, k_lin, k_ang, k_ang, k_ang)`, one stiffness per block (the
//! `[arm] kp` of a scenario is diagonal in world axes, so it cannot follow `Λ`'s principal
//! axes): `k_lin = ω_lin² / λ_max(M_tt)`, `k_ang = ω_ang² / λ_max(M_rr)`, with `M = Λ⁻¹ =
//! J H⁻¹ Jᵀ` the end effector's mobility and `M_tt`, `M_rr` its translation and rotation
//! blocks. `1 / λ_max(M_tt)` is the lightest inertia a push meets along any direction with
//! the rotation free, so `ω_lin` is the fastest translational mode (rotation alike, up to the
//! coupling of the blocks). A stiffness per axis from `Λ_ii` instead puts a light wrist roll
//! (inertia 1e-3 kg m² against 0.05 about the other axes) at 140-210 rad/s and leaves the
//! sampled loop 2-4 ms of delay margin (Kinova, xArm7). The damping is not written as
//! numbers: the scenario says `damping_ratio = 1`, and the loader makes the full `K_Dm` that
//! gives every mode of `Λ ẍ + K_D ẋ + K_P x = 0` that ratio (`arm_ctrl::modal_damping`), from
//! the same `Λ`. The slower modes sit below `ω` by the square root of the inertia ratios; the
//! header of the scenario lists them all.
//!
//! Defaults from the paper scenario (`scenarios/paper_multirate.toml`): the LWR's 200 N/m and
//! 10 N m/rad put its fastest modes at 5.3 and 20 rad/s.

use arm_ctrl::{SingularInertia, operational_space_inertia};
use model::{Configuration, Data, Model, crba, jacobians};
use nalgebra::{DMatrix, Matrix6};

/// Default `ω_lin` (rad/s): the paper scenario's fastest translational mode.
pub const DEFAULT_WN_LINEAR: f64 = 5.3;
/// Default `ω_ang` (rad/s): the paper scenario's fastest rotational mode.
pub const DEFAULT_WN_ANGULAR: f64 = 20.0;

/// The chosen natural frequencies (rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmFrequencies {
    pub linear: f64,
    pub angular: f64,
}

impl Default for ArmFrequencies {
    fn default() -> Self {
        Self {
            linear: DEFAULT_WN_LINEAR,
            angular: DEFAULT_WN_ANGULAR,
        }
    }
}

/// `Λ` (base floating) of `model` at joint angles `q`, base at the origin.
pub fn floating_base_lambda(model: &Model, q: &[f64]) -> Result<Matrix6<f64>, SingularInertia> {
    let mut cfg = Configuration::neutral(model);
    cfg.q.copy_from_slice(q);
    let mut data = Data::new(model);
    let h = crba(model, &mut data, &cfg).clone();
    jacobians(model, &mut data, &cfg);
    let n = model.nj();
    let mut j = DMatrix::zeros(6, model.nv());
    j.view_mut((0, 0), (6, 6)).copy_from(&data.jb);
    j.view_mut((0, 6), (6, n)).copy_from(&data.jm);
    operational_space_inertia(&h, &j)
}

/// `K_Pm` (N/m, N m/rad) from `Λ` and the frequencies; `None` if `Λ` is singular.
pub fn arm_stiffness(lambda: &Matrix6<f64>, wn: ArmFrequencies) -> Option<[f64; 6]> {
    let mobility = lambda.try_inverse()?;
    let lightest = |i: usize| {
        let block = mobility.fixed_view::<3, 3>(i, i).into_owned();
        let sym = 0.5 * (block + block.transpose());
        1.0 / sym.symmetric_eigenvalues().max()
    };
    let k_lin = wn.linear * wn.linear * lightest(0);
    let k_ang = wn.angular * wn.angular * lightest(3);
    Some([k_lin, k_lin, k_lin, k_ang, k_ang, k_ang])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fastest_mode_of_each_block_is_its_frequency() {
        // A light axis (0.001) among heavier ones, blocks uncoupled: the stiffness follows
        // the light one, which then rings at wn, the others slower.
        let lambda =
            Matrix6::from_diagonal(&nalgebra::Vector6::new(2.0, 3.0, 4.0, 0.05, 0.001, 0.03));
        let wn = ArmFrequencies {
            linear: 5.0,
            angular: 20.0,
        };
        let kp = arm_stiffness(&lambda, wn).unwrap();
        assert!((kp[0] - 50.0).abs() < 1e-9 && kp[0] == kp[2]);
        assert!((kp[3] - 0.4).abs() < 1e-12 && kp[3] == kp[5]);
        let gains = arm_ctrl::PdGains::new(
            Matrix6::from_diagonal(&nalgebra::Vector6::from(kp)),
            arm_ctrl::modal_damping(
                &lambda,
                &Matrix6::from_diagonal(&nalgebra::Vector6::from(kp)),
                1.0,
            )
            .unwrap(),
        )
        .unwrap();
        let fastest = arm_ctrl::task_modes(&lambda, &gains)
            .iter()
            .map(|m| m.0)
            .fold(0.0, f64::max);
        assert!((fastest - 20.0).abs() < 1e-6, "{fastest}");
    }

    #[test]
    fn a_rotated_light_axis_is_found() {
        // The light axis along (1, 1, 0)/sqrt(2), not a world axis: a diagonal Lambda_ii rule
        // would miss it.
        let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), 0.25 * PI);
        let block = r.matrix()
            * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(0.001, 0.05, 0.03))
            * r.matrix().transpose();
        let mut lambda = Matrix6::identity();
        lambda.fixed_view_mut::<3, 3>(3, 3).copy_from(&block);
        let kp = arm_stiffness(
            &lambda,
            ArmFrequencies {
                linear: 1.0,
                angular: 10.0,
            },
        )
        .unwrap();
        assert!((kp[3] - 0.1).abs() < 1e-9, "{kp:?}");
    }

    use std::f64::consts::PI;
}
