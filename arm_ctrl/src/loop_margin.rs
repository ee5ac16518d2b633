//! How much delay the 1 kHz arm loop of eqs. (7), (15) tolerates: the spectral radius of the
//! sampled closed loop, linearised at a configuration, with `d` periods of extra delay between
//! the state the arm controller reads and the torque the plant applies.
//!
//! Linearisation (at rest, at the set-point; Coriolis terms vanish to first order). Coordinates
//! `δ = [δp_b; δθ_b; δq]` (base position, base rotation vector in world, joints), `δ̇ = ν` of
//! `model::conventions`; the plant is `H ν̇ = u`, `u = [F_b; τ]` (eq. 1), sampled with a
//! zero-order hold over `T_m`:
//! `δ⁺ = δ + T ν + T²/2 H⁻¹ u`, `ν⁺ = ν + T H⁻¹ u`.
//! The end-effector pose error of eqs. (3)-(5) is `Δx_m = −J δ` with `J = [J_b  J_m]` (eq. 2), so
//! eq. (15) reads `F_m(k) = −K_P J δ(k) − K_D J ν(k)`. The schedule is the one the nodes run: the
//! plant publishes `x(k)`, and the torque that acts over `[k, k+1)` is `τ(k) = J_mᵀ F_m(k − d)`
//! (eq. 7), `d = d_in + d_out` the periods added on `state_to_arm` and `arm_to_plant`.
//! With base gains, the base controller of eq. (16) runs every period (`T_b = T_m`, the
//! continuous case of Fig. 2), reads `x(k)` and the newest `F_m` it has, `F_m(k − d_in)`:
//! `F_b(k) = −K_Pb δ_b(k) − K_Db ν_b(k) + J_bᵀ F_m(k − d_in)`. Without base gains the base floats
//! (`F_b = 0`), where the end effector feels the smaller, floating-base inertia.
//!
//! The state is `[δ; ν; F_m(k−1); …; F_m(k−d)]`. Directions neither controller acts on (the arm's
//! null space, a floating base's drift) keep eigenvalues at exactly 1; they are set apart (within
//! [`UNIT_MODE_TOL`]) and the radius is taken over the rest.

use control_types::PdGains;
use nalgebra::{DMatrix, Matrix6};

/// Eigenvalues this close to 1 belong to uncontrolled directions (null space, free drift).
pub const UNIT_MODE_TOL: f64 = 1e-6;

/// The robot at the linearisation point: what `model::crba` and `model::jacobians` give.
#[derive(Debug, Clone)]
pub struct LinearizedRobot {
    /// Mass matrix `H` of eq. (1), `nv × nv`.
    pub h: DMatrix<f64>,
    /// `J_b` of eq. (2).
    pub jb: Matrix6<f64>,
    /// `J_m` of eq. (2), `6 × n`.
    pub jm: DMatrix<f64>,
}

/// Where the added periods of delay sit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoopDelay {
    /// Periods on `state_to_arm` (the arm reads `x(k − d_in)`).
    pub d_in: usize,
    /// Periods on `arm_to_plant` (the plant applies the torque `d_out` periods after it was sent).
    pub d_out: usize,
}

impl LoopDelay {
    /// `d` periods split as the two channels would carry them: half each, the odd one out.
    pub fn split(d: usize) -> Self {
        Self {
            d_in: d / 2,
            d_out: d - d / 2,
        }
    }

    fn total(&self) -> usize {
        self.d_in + self.d_out
    }
}

/// The closed-loop transition matrix of the module docs.
pub fn closed_loop_matrix(
    robot: &LinearizedRobot,
    arm: &PdGains,
    base: Option<&PdGains>,
    t_m: f64,
    delay: LoopDelay,
) -> DMatrix<f64> {
    let nv = robot.h.nrows();
    let n = robot.jm.ncols();
    let d = delay.total();
    let nz = 2 * nv;
    let dim = nz + 6 * d;
    let h_inv = robot
        .h
        .clone()
        .try_inverse()
        .unwrap_or_else(|| DMatrix::zeros(nv, nv));
    // J = [J_b J_m]; F_m(k) = G z(k).
    let mut j = DMatrix::zeros(6, nv);
    j.view_mut((0, 0), (6, 6)).copy_from(&robot.jb);
    j.view_mut((0, 6), (6, n)).copy_from(&robot.jm);
    let mut g = DMatrix::zeros(6, nz);
    g.view_mut((0, 0), (6, nv)).copy_from(&(-(arm.kp() * &j)));
    g.view_mut((0, nv), (6, nv)).copy_from(&(-(arm.kd() * &j)));
    // u(k) = U_z z(k) + U_in F_m(k - d_in) + U_out F_m(k - d).
    let mut u_z = DMatrix::zeros(nv, nz);
    let mut u_in = DMatrix::zeros(nv, 6);
    let mut u_out = DMatrix::zeros(nv, 6);
    u_out
        .view_mut((6, 0), (n, 6))
        .copy_from(&robot.jm.transpose());
    if let Some(b) = base {
        u_z.view_mut((0, 0), (6, 6)).copy_from(&(-b.kp()));
        u_z.view_mut((0, nv), (6, 6)).copy_from(&(-b.kd()));
        u_in.view_mut((0, 0), (6, 6))
            .copy_from(&robot.jb.transpose());
    }
    // F_m(k - i) as a row block of the state: i = 0 is G z(k); i >= 1 the history slot i.
    let rows_of = |i: usize, coef: &DMatrix<f64>, u_total: &mut DMatrix<f64>| {
        if i == 0 {
            let mut v = u_total.view_mut((0, 0), (nv, nz));
            v += coef * &g;
        } else {
            let col = nz + 6 * (i - 1);
            let mut v = u_total.view_mut((0, col), (nv, 6));
            v += coef;
        }
    };
    let mut u_full = DMatrix::zeros(nv, dim);
    u_full.view_mut((0, 0), (nv, nz)).copy_from(&u_z);
    rows_of(delay.d_in, &u_in, &mut u_full);
    rows_of(d, &u_out, &mut u_full);
    // z(k+1) = A z(k) + B u(k).
    let mut a = DMatrix::zeros(dim, dim);
    let mut ad = DMatrix::identity(nz, nz);
    ad.view_mut((0, nv), (nv, nv))
        .copy_from(&(DMatrix::identity(nv, nv) * t_m));
    let mut bd = DMatrix::zeros(nz, nv);
    bd.view_mut((0, 0), (nv, nv))
        .copy_from(&(&h_inv * (0.5 * t_m * t_m)));
    bd.view_mut((nv, 0), (nv, nv)).copy_from(&(&h_inv * t_m));
    let mut top = bd * u_full;
    {
        let mut v = top.view_mut((0, 0), (nz, nz));
        v += ad;
    }
    a.view_mut((0, 0), (nz, dim)).copy_from(&top);
    // History: slot 1 <- G z(k), slot i+1 <- slot i.
    if d > 0 {
        a.view_mut((nz, 0), (6, nz)).copy_from(&g);
        for i in 1..d {
            let (r, c) = (nz + 6 * i, nz + 6 * (i - 1));
            a.view_mut((r, c), (6, 6))
                .copy_from(&DMatrix::identity(6, 6));
        }
    }
    a
}

/// Spectral radius of [`closed_loop_matrix`] over the controlled modes (below 1: stable).
pub fn spectral_radius(
    robot: &LinearizedRobot,
    arm: &PdGains,
    base: Option<&PdGains>,
    t_m: f64,
    delay: LoopDelay,
) -> f64 {
    let a = closed_loop_matrix(robot, arm, base, t_m, delay);
    // Bounded iterations: a Schur decomposition that does not converge is read as "not shown
    // stable" (infinite radius), never as a hang.
    let Some(schur) = a.try_schur(1e-12, 1_000_000) else {
        return f64::INFINITY;
    };
    schur
        .complex_eigenvalues()
        .iter()
        .filter(|l| (*l - nalgebra::Complex::new(1.0, 0.0)).norm() > UNIT_MODE_TOL)
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

/// The largest total delay (periods, split as [`LoopDelay::split`]) up to `limit` at which the
/// loop is still stable, or `None` if it is unstable already without delay.
pub fn delay_margin_periods(
    robot: &LinearizedRobot,
    arm: &PdGains,
    base: Option<&PdGains>,
    t_m: f64,
    limit: usize,
) -> Option<usize> {
    let stable = |d| spectral_radius(robot, arm, base, t_m, LoopDelay::split(d)) < 1.0;
    if !stable(0) {
        return None;
    }
    // Stability is lost once as the delay grows for these loops: double until it is lost
    // (the cost grows with the cube of the state's size), then bisect.
    let (mut lo, mut hi) = (0, 1);
    while hi < limit && stable(hi) {
        lo = hi;
        hi = (2 * hi).min(limit);
    }
    if hi == limit && stable(hi) {
        return Some(limit);
    }
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if stable(mid) { lo = mid } else { hi = mid }
    }
    Some(lo)
}

/// Continuous-time modes of the end-effector task `Λ ẍ + K_D ẋ + K_P x = 0` (eq. 8 on the
/// operational-space inertia): `(natural frequency rad/s, damping ratio)` per mode, sorted by
/// frequency. An overdamped pair shows as two real modes with ratio 1.
pub fn task_modes(lambda: &Matrix6<f64>, arm: &PdGains) -> Vec<(f64, f64)> {
    let Some(l_inv) = lambda.try_inverse() else {
        return Vec::new();
    };
    let mut a = DMatrix::zeros(12, 12);
    a.view_mut((0, 6), (6, 6))
        .copy_from(&Matrix6::<f64>::identity());
    a.view_mut((6, 0), (6, 6)).copy_from(&(-(l_inv * arm.kp())));
    a.view_mut((6, 6), (6, 6)).copy_from(&(-(l_inv * arm.kd())));
    let mut modes: Vec<(f64, f64)> = a
        .complex_eigenvalues()
        .iter()
        .filter(|s| s.im >= 0.0)
        .map(|s| {
            let w = s.norm();
            (w, if w > 0.0 { -s.re / w } else { 1.0 })
        })
        .collect();
    modes.sort_by(|x, y| x.0.total_cmp(&y.0));
    modes
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DVector, Vector6};

    /// One free body: H = diag(m, m, m, I, I, I), end effector at its centre, no arm joints
    /// but one dummy joint that nothing acts on.
    fn body(m: f64, i: f64) -> LinearizedRobot {
        let mut d = vec![m, m, m, i, i, i];
        d.push(1.0);
        LinearizedRobot {
            h: DMatrix::from_diagonal(&DVector::from_vec(d)),
            jb: Matrix6::identity(),
            jm: DMatrix::zeros(6, 1),
        }
    }

    fn gains(kp: f64, kd: f64) -> PdGains {
        PdGains::from_diagonal(&[kp; 6], &[kd; 6]).unwrap()
    }

    #[test]
    fn a_sampled_damper_is_unstable_past_two_and_stable_below() {
        // Base PD only (the arm's J_m is zero): v+ = (1 - kd T / m) v, plus the spring; with
        // the spring negligible the limit is kd T / m = 2, as README says of the base loop.
        let r = body(1.0, 1.0);
        let arm = gains(0.0, 0.0);
        let t = 0.001;
        let below = gains(1e-6, 1.9 / t);
        let above = gains(1e-6, 2.1 / t);
        let d0 = LoopDelay::split(0);
        assert!(spectral_radius(&r, &arm, Some(&below), t, d0) < 1.0);
        assert!(spectral_radius(&r, &arm, Some(&above), t, d0) > 1.0);
    }

    #[test]
    fn the_radius_matches_a_hand_computed_second_order_loop() {
        // Single axis: m x'' = -kp x - kd x', sampled with ZOH. Closed loop
        // [x; v]+ = [[1 - a T/2, T - b T/2], [-a, 1 - b]] [x; v] with a = kp T / m, b = kd T / m.
        let (m, kp, kd, t) = (2.0, 50.0, 8.0, 0.01);
        let r = body(m, m);
        let arm = gains(0.0, 0.0);
        let base = gains(kp, kd);
        let (a, b) = (kp * t / m, kd * t / m);
        let hand = nalgebra::Matrix2::new(1.0 - a * t / 2.0, t - b * t / 2.0, -a, 1.0 - b);
        let want = hand
            .complex_eigenvalues()
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max);
        let got = spectral_radius(&r, &arm, Some(&base), t, LoopDelay::split(0));
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }

    #[test]
    fn delay_shrinks_the_margin_and_the_search_finds_the_edge() {
        // The arm acting on free bodies through J_m = I (a 6-joint "arm" whose joints are the
        // bodies' own axes is the same loop as a PD with its input delayed). Masses differ per
        // axis and the damping is a little under critical, so that no eigenvalue is repeated
        // (a defective repeated root slows the QR iteration down to a crawl).
        let mut h = DMatrix::identity(12, 12);
        for i in 0..6 {
            h[(i, i)] = 100.0 + 10.0 * i as f64;
            h[(6 + i, 6 + i)] = 1.0 + 0.1 * i as f64;
        }
        let r = LinearizedRobot {
            h,
            jb: Matrix6::zeros(),
            jm: DMatrix::identity(6, 6),
        };
        let t = 0.001;
        // 20 rad/s on the lightest axis, zeta 0.95 there.
        let arm = gains(400.0, 38.0);
        // The "base" half under a slow PD of its own, so that no direction is left uncontrolled.
        let base = gains(100.0, 200.0);
        let margin = delay_margin_periods(&r, &arm, Some(&base), t, 48).unwrap();
        // Continuous estimate: crossover ~ 2 wn, phase margin ~ 75 deg = 1.3 rad, so about
        // 1.3 / (2 * 20) = 33 ms on the fastest axis; the sampled loop loses a little more.
        assert!((20..=40).contains(&margin), "margin {margin}");
        let just = spectral_radius(&r, &arm, Some(&base), t, LoopDelay::split(margin));
        let past = spectral_radius(&r, &arm, Some(&base), t, LoopDelay::split(margin + 1));
        assert!(just < 1.0 && past >= 1.0, "{just} {past}");
        let lambda = Matrix6::from_diagonal(&Vector6::new(1.0, 1.1, 1.2, 1.3, 1.4, 1.5));
        for ((w, z), m) in task_modes(&lambda, &arm)
            .iter()
            .zip([1.5, 1.4, 1.3, 1.2, 1.1, 1.0])
        {
            let wn = (400.0_f64 / m).sqrt();
            assert!(
                (w - wn).abs() < 1e-6 && (z - 38.0 / (2.0 * m * wn)).abs() < 1e-6,
                "{w} {z}"
            );
        }
    }
}
