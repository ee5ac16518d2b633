//! The sampled damper's stability limit: an extension of eqs. (20)-(21).
//!
//! # Why a limit
//! Eq. (20), `β(k) = −E(k) / (ẋ(k)² T_m)`, sizes the damper to dissipate the whole deficit in
//! one period. Nothing bounds it: just above the dead zone a small deficit asks for an
//! enormous `β`. But the damper is sampled: `F_pc(k) = −β ẋ(k)` is held over `T_m`
//! (zero-order hold), so on a body of inertia `M` alone the next velocity is
//! `ẋ(k+1) ≈ ẋ(k) (1 − β T_m / M)`, an explicit Euler step of `M ẍ = −β ẋ`. It reverses the
//! velocity for `β > M / T_m` and amplifies it for `β > 2 M / T_m`: the PC itself then injects
//! energy (the observer books it, asks for more damping, and the pulse train grows).
//!
//! # Which inertia
//! `M_i = 1 / A_ii` with `A = (H⁻¹)_bb` the base block of the inverse of eq. (1)'s mass
//! matrix at the current configuration ([`crate::BaseMobility`]): the base's response to a
//! wrench impulse with the arm's joints free. Free, because within one period nothing reacts
//! to the PC's force but inertia: the arm controller's torques are computed from the state at
//! the period's start and held (they react one period later), and the base controller's
//! wrench is held for `T_b`. With the joints free the base's apparent inertia is the
//! smallest it can be (the arm swings away instead of being carried), so the limit is the
//! conservative one; the locked-arm inertia (the composite rigid body) would overestimate
//! `M` by up to the arm's share.
//!
//! # Several dofs at once
//! All six dofs share the base, so the held PC wrench `F_pc = −B ẋ`, `B = diag(β)`, changes
//! the velocity by `ẋ(k+1) ≈ (I − T_m A B) ẋ(k)`. `A B` is similar to `A^{1/2} B A^{1/2}`,
//! symmetric positive semi-definite, so its eigenvalues `μ` are real and `≥ 0`; the update
//! reverses no mode if `T_m μ_max ≤ 1` and is stable if `T_m μ_max < 2`. Per-dof limits
//! `β_i ≤ c · 2 M_i / T_m` alone give `T_m μ_max ≤ 2c · λ_max(D^{-1/2} A D^{-1/2})`
//! (`D = diag A`), and that correlation matrix's `λ_max` lies between 1 and the number of
//! damped dofs: no fraction `c` below 1 is safe for six dofs in general. On this robot the
//! 150 kg base dominates and it is small (1.05 at the paper's `q(0)`, 1.17 at another pose,
//! `passivity/tests/base_mobility.rs`), but it depends on the arm, so it is not assumed:
//! both bounds are applied every period, allocation-free:
//! 1. per dof: `β_i ≤ c · 2 M_i / T_m` (the one-dof bound; it alone decides when one dof acts);
//! 2. jointly: if `ρ = T_m λ_max(B^{1/2} A B^{1/2}) > 2c`, every `β_i` is scaled by `2c / ρ`
//!    (same direction of the PC wrench, smaller), so that `T_m μ_max ≤ 2c` exactly.
//!
//! # Delay in the PC's loop
//! If the PC's force reaches the base `d` periods after the state it was computed from (the
//! delays of `state_to_passivity` and `pc_to_plant`, in whole periods), the one-dof update is
//! `ẋ(k+1) = ẋ(k) − g ẋ(k−d)`, `g = β T_m / M`, whose roots of `z^{d+1} − z^d + g = 0` stay
//! inside the unit circle iff `0 < g < 2 sin(π / (2 (2d + 1)))` ([`edge_gain`]: 2 for `d = 0`,
//! 0.618 for 2, 0.347 for 4 periods). The edge `2` above becomes that gain: the limit is
//! `β_i ≤ c · edge_gain(d) · M_i / T_m`, jointly `T_m μ_max ≤ c · edge_gain(d)`. The delay is
//! the configured one (`scenario::Setup` passes it); an unknown extra delay is what the
//! fraction `c` is there for.
//!
//! # The fraction
//! `c = 0.5` by default (`[passivity] beta_limit = 0.5`): `T_m μ_max ≤ 1`, the damper at most
//! stops a mode in one period and never reverses it, with a factor 2 to the stability edge for
//! what the model does not see (the held arm torques' and RK4's departure from the explicit
//! step, inertia errors of a few per cent). `inf` is eq. (20) as printed (no limit).
//!
//! # Energy
//! A limited `β` dissipates less than the deficit this period. The observer is fed the PC
//! force the plant actually applied (eq. 19, `pc_applied`), so what was not dissipated stays
//! in `E_obs` and the PC keeps acting in the next periods until the port is passive again
//! (eq. 17): passivity is restored over several periods instead of one.

use nalgebra::{Matrix6, Vector6};

/// The stability edge of the sampled damper's gain `g = β T_m / M` with `d` periods of delay
/// in its loop: `2 sin(π / (2 (2d + 1)))` (2 without delay).
pub fn edge_gain(delay_periods: u32) -> f64 {
    let d = f64::from(delay_periods);
    2.0 * (std::f64::consts::PI / (2.0 * (2.0 * d + 1.0))).sin()
}

/// `β_max,i = c · edge / (T_m A_ii)` (N s/m, N m s/rad), `edge` = [`edge_gain`] (2 without
/// delay): the per-dof limit (step 1 above). Infinite where `A_ii` is not positive.
pub fn beta_max(mobility: &Matrix6<f64>, t_m: f64, fraction: f64, edge: f64) -> Vector6<f64> {
    Vector6::from_fn(|i, _| {
        let a = mobility[(i, i)];
        if a > 0.0 {
            fraction * edge / (t_m * a)
        } else {
            f64::INFINITY
        }
    })
}

/// The joint scaling (step 2 above): the factor `s ≤ 1` that makes
/// `T_m λ_max(s B^{1/2} A B^{1/2}) ≤ c · edge`, 1 when it already holds.
pub fn joint_scale(
    beta: &Vector6<f64>,
    mobility: &Matrix6<f64>,
    t_m: f64,
    fraction: f64,
    edge: f64,
) -> f64 {
    if beta.iter().filter(|b| **b > 0.0).count() < 2 {
        // One dof: its own limit is the exact condition (λ_max = T_m β_i A_ii).
        return 1.0;
    }
    let root = beta.map(|b| b.max(0.0).sqrt());
    let m = Matrix6::from_fn(|i, j| root[i] * mobility[(i, j)] * root[j]) * t_m;
    let rho = m.symmetric_eigenvalues().max();
    let edge = edge * fraction;
    if rho > edge && rho.is_finite() {
        edge / rho
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A base whose x and rx are coupled (an arm's reach), its apparent inertias 100 kg and
    /// 20 kg m².
    fn mobility() -> Matrix6<f64> {
        let mut h = Matrix6::from_diagonal(&Vector6::new(120.0, 150.0, 150.0, 30.0, 25.0, 25.0));
        h[(0, 3)] = 30.0;
        h[(3, 0)] = 30.0;
        h.try_inverse().unwrap()
    }

    /// The explicit update `(I − T_m A B)` under the limit: no eigenvalue below `1 − 2c`.
    #[test]
    fn limited_update_reverses_no_mode() {
        let (a, t) = (mobility(), 1e-3);
        for c in [0.25, 0.5, 0.9] {
            let max = beta_max(&a, t, c, 2.0);
            // Ask for far too much on every dof.
            let mut beta = Vector6::repeat(1e9).inf(&max);
            beta *= joint_scale(&beta, &a, t, c, 2.0);
            let step = Matrix6::identity() - a * Matrix6::from_diagonal(&beta) * t;
            let eig = step.complex_eigenvalues();
            for e in eig.iter() {
                assert!(
                    e.im.abs() < 1e-9 && e.re >= 1.0 - 2.0 * c - 1e-9,
                    "c {c}: {e}"
                );
                assert!(e.re <= 1.0 + 1e-12);
            }
            // The bound is reached: the largest mode sits at the edge.
            let lowest = eig.iter().map(|e| e.re).fold(f64::MAX, f64::min);
            assert!((lowest - (1.0 - 2.0 * c)).abs() < 1e-9, "c {c}: {lowest}");
        }
    }

    /// One dof: the limit is `c 2 M / T_m` with `M = 1 / A_ii`, no joint scaling.
    #[test]
    fn single_dof_limit_is_two_m_over_t() {
        let (a, t) = (mobility(), 1e-3);
        let max = beta_max(&a, t, 0.5, 2.0);
        assert!((max[0] - 1.0 / (t * a[(0, 0)])).abs() < 1e-6);
        let beta = Vector6::new(0.0, 0.0, 0.0, 0.0, max[4], 0.0);
        assert_eq!(joint_scale(&beta, &a, t, 0.5, 2.0), 1.0);
        // Uncoupled dofs at their own limits need no scaling; coupled ones do.
        let beta = Vector6::new(0.0, max[1], 0.0, 0.0, max[4], 0.0);
        assert!((joint_scale(&beta, &a, t, 0.5, 2.0) - 1.0).abs() < 1e-12);
        let beta = Vector6::new(max[0], 0.0, 0.0, max[3], 0.0, 0.0);
        assert!(joint_scale(&beta, &a, t, 0.5, 2.0) < 0.99);
    }

    /// Without the limit, the explicit step of eq. (20)'s damper on a 20 kg m² base reverses
    /// and amplifies the velocity (the gain of −11 at β = 5.1e5 N m s/rad); limited,
    /// it damps without reversing.
    #[test]
    fn the_printed_law_can_amplify_the_limited_cannot() {
        let (m, t) = (20.0, 1e-3);
        let gain = |beta: f64| 1.0 - beta * t / m;
        assert!(gain(5.1e5) < -20.0);
        let mut a = Matrix6::zeros();
        a[(4, 4)] = 1.0 / m;
        let max = beta_max(&a, t, 0.5, 2.0);
        assert!((gain(max[4].min(5.1e5))).abs() < 1e-12);
    }

    /// `ẋ(k+1) = ẋ(k) − g ẋ(k−d)` simulated: just below the edge it decays, just above it grows.
    #[test]
    fn delayed_damper_edge() {
        let grows = |g: f64, d: usize| {
            let mut v = vec![1.0; d + 1];
            for k in d..20_000 {
                let next = v[k] - g * v[k - d];
                v.push(next);
            }
            v[v.len() - 1].abs() > 1.0
        };
        assert_eq!(edge_gain(0), 2.0);
        for d in [0usize, 1, 2, 4, 10] {
            let e = edge_gain(d as u32);
            assert!(
                !grows(0.99 * e, d) && grows(1.01 * e, d),
                "d = {d}, edge {e}"
            );
        }
    }
}
