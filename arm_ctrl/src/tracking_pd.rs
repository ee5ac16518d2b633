//! The Cartesian PD of eq. (8) for a moving reference (the tracking case the paper leaves to
//! future work), with the reference's velocity in the damping term and an acceleration
//! feed-forward.
//!
//! # Law
//! `F_m = K_P Δx + K_D (ẋ_ref − ẋ) + Λ₀ ẍ_ref`, all world frame, `[linear; angular]`:
//! `Δx = [p_ref − p; Δφ(R_ref, R)]` (eqs. 3-5 against the reference at the state's time),
//! `ẋ_ref = [v_ref; ω_ref]`, `ẍ_ref = [a_ref; α_ref]`.
//!
//! # Derivation
//! With `τ = J_mᵀ F_m` (eq. 7) at the fast rate, the end effector moves as
//! `Λ(q) ẍ + μ(q, q̇) = F_m + F_c` (operational space, `Λ = (J H⁻¹ Jᵀ)⁻¹` with `J = [J_b J_m]`
//! of eq. 2, `μ` the Coriolis/centrifugal and `Λ̇` terms, `F_c` what the base controller's
//! wrench does at the end effector). With `e = x_ref − x` (to first order in the rotation
//! error), substituting the law gives
//! `Λ ë + K_D ė + K_P e = (Λ − Λ₀) ẍ_ref + μ − F_c`:
//! the error obeys the regulation loop of eq. (8), driven only by what the feed-forward's model
//! misses. Without `K_D ẋ_ref` the damper would brake the reference's motion (a lag of
//! `K_P⁻¹ K_D ẋ_ref`); without the feed-forward the lag is `K_P⁻¹ Λ ẍ_ref`.
//!
//! # Model of the feed-forward
//! `Λ₀` is the floating-base operational-space inertia at the initial configuration, the one
//! `damping_ratio` already computes its damping from (`scenario`, `arm_gains`), held for the
//! run: no mass matrix and no factorisation at 1 kHz, nothing allocated. It is exact near
//! `q(0)`; the rest, `(Λ(q) − Λ₀) ẍ_ref`, and `μ` are disturbances the PD rejects. With a
//! constant reference (`ẋ_ref = ẍ_ref = 0`) the law is eq. (8); the units keep eq. (8)'s own
//! code path then, so that regulation runs are unchanged bit for bit.

use nalgebra::{Matrix6, Vector6};

/// `F_m = K_P Δx + K_D (ẋ_ref − ẋ) + Λ₀ ẍ_ref` (module docs).
pub fn tracking_pd(
    kp: &Matrix6<f64>,
    kd: &Matrix6<f64>,
    dx: &Vector6<f64>,
    xdot: &Vector6<f64>,
    xdot_ref: &Vector6<f64>,
    lambda0: &Matrix6<f64>,
    xddot_ref: &Vector6<f64>,
) -> Vector6<f64> {
    kp * dx + kd * (xdot_ref - xdot) + lambda0 * xddot_ref
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cartesian_pd;

    #[test]
    fn hand_values_and_regulation_limit() {
        let kp = Matrix6::from_diagonal(&Vector6::new(100.0, 100.0, 100.0, 10.0, 10.0, 10.0));
        let kd = Matrix6::from_diagonal(&Vector6::new(20.0, 20.0, 20.0, 2.0, 2.0, 2.0));
        let lambda = Matrix6::from_diagonal(&Vector6::new(5.0, 5.0, 5.0, 0.1, 0.1, 0.1));
        let dx = Vector6::new(0.1, 0.0, -0.2, 0.05, 0.0, 0.0);
        let xd = Vector6::new(0.5, 1.0, 0.0, 0.0, 0.0, -1.0);
        let xd_ref = Vector6::new(0.5, 0.0, 0.1, 0.0, 0.0, 0.0);
        let xdd_ref = Vector6::new(1.0, 0.0, 0.0, 0.0, 2.0, 0.0);
        // f = [10 + 20*0 + 5*1, 20*(-1), -20 + 20*0.1], n = [0.5, 0 + 0.1*2, 2*1]
        let f = tracking_pd(&kp, &kd, &dx, &xd, &xd_ref, &lambda, &xdd_ref);
        let want = Vector6::new(15.0, -20.0, -18.0, 0.5, 0.2, 2.0);
        assert!((f - want).amax() < 1e-12, "{f}");
        // A reference at rest gives eq. (8).
        let z = Vector6::zeros();
        let reg = tracking_pd(&kp, &kd, &dx, &xd, &z, &lambda, &z);
        assert!((reg - cartesian_pd(&kp, &kd, &dx, &xd)).amax() < 1e-15);
    }
}
