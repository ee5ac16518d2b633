//! Passivity controller (PC): the variable damper of eq. (20) and its force, eq. (21), for
//! one degree of freedom.

use crate::error::{PassivityError, require_cap, require_non_negative_finite, require_positive};
use serde::{Deserialize, Serialize};

/// How much energy the PC dissipates once `E_obs(k) < −E(0)` (eq. 20). Identical when `E0 = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Deficit {
    /// As printed in eq. (20): `β = −E_obs / (ẋ² T_m)`, i.e. deficit `−E_obs(k)`; the PC
    /// restores `E_obs` to 0 (dissipating `E0` more than strictly needed).
    #[default]
    Paper,
    /// Hannaford-Ryu with initial storage: deficit `−(E_obs(k) + E0)`; restores exactly to
    /// `−E0`, the least dissipation that satisfies eq. (17).
    Threshold,
}

/// PC result for one dof at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PcDof {
    /// Damping `β(k) ≥ 0` (N s/m or N m s/rad), after the force cap.
    pub beta: f64,
    /// `F_pc(k) = −β(k) ẋ(k)` (eq. 21), always finite; opposes the velocity.
    pub f_pc: f64,
    /// The PC produces a non-zero force this sample.
    pub active: bool,
    /// The force cap or the damping limit reduced `β`; the rest of the deficit is carried to
    /// later samples.
    pub saturated: bool,
}

/// Variable damper for one dof (eqs. 20-21) with the guards of the TDPA literature.
///
/// Guards: (a) dead zone `|ẋ| < v_min`: no action, `E_obs` stays negative so the deficit is
/// carried over (this also covers ẋ = 0 and subnormal ẋ); (b) `|F_pc| ≤ f_max` (`+∞` = no
/// cap): `β` is reduced, the deficit not dissipated remains in the observer because the
/// observer is fed the force actually applied; (c) if the needed force is not representable
/// (overflow) the PC does nothing that sample. Thus `f_pc` is finite for any input, and a
/// NaN `e_obs` or `ẋ` gives no action.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassivityController {
    t_m: f64,
    e0: f64,
    deficit: Deficit,
    v_min: f64,
    f_max: f64,
}

impl PassivityController {
    /// `t_m` s (> 0), `e0` = `E(0)` J (≥ 0, finite), `v_min` m/s or rad/s (> 0, finite),
    /// `f_max` N or N m (≥ 0, `+∞` allowed). Errors name the field.
    pub fn new(
        t_m: f64,
        e0: f64,
        deficit: Deficit,
        v_min: f64,
        f_max: f64,
    ) -> Result<Self, PassivityError> {
        require_positive("t_m", t_m)?;
        require_non_negative_finite("e0", e0)?;
        require_positive("v_min", v_min)?;
        require_cap("f_max", f_max)?;
        Ok(Self {
            t_m,
            e0,
            deficit,
            v_min,
            f_max,
        })
    }

    /// Energy the PC should dissipate now (J), 0 when `E_obs ≥ −E0` (eq. 20 condition).
    pub fn deficit(&self, e_obs: f64) -> f64 {
        // Written so that NaN gives 0.
        if e_obs < -self.e0 {
            match self.deficit {
                Deficit::Paper => -e_obs,
                Deficit::Threshold => -(e_obs + self.e0),
            }
        } else {
            0.0
        }
    }

    /// `β(k)` (eq. 20) and `F_pc(k)` (eq. 21) from `E_obs(k)` and `ẋ(k)`.
    ///
    /// Uncapped, `|F_pc| = deficit / (|ẋ| T_m)` so that `−F_pc ẋ T_m` (the energy the next
    /// observer update credits) equals the deficit.
    pub fn compute(&self, e_obs: f64, v: f64) -> PcDof {
        self.compute_limited(e_obs, v, f64::INFINITY)
    }

    /// [`Self::compute`] with `β ≤ beta_max` (the sampled damper's limit,
    /// [`crate::damping_limit`]); `+∞` is eq. (20) as printed. Like the force cap, the limit
    /// leaves the rest of the deficit in the observer.
    pub fn compute_limited(&self, e_obs: f64, v: f64, beta_max: f64) -> PcDof {
        let deficit = self.deficit(e_obs);
        let speed = v.abs();
        // Dead zone; a NaN speed falls in it too.
        if deficit <= 0.0 || speed.is_nan() || speed < self.v_min {
            return PcDof::default();
        }
        let needed = deficit / (speed * self.t_m);
        if !needed.is_finite() {
            return PcDof::default();
        }
        // `beta_max * speed` is finite or +inf (speed ≥ v_min > 0, beta_max ≥ 0 or NaN-free).
        let cap = self.f_max.min(beta_max * speed);
        let (force, saturated) = if needed > cap {
            (cap, true)
        } else {
            (needed, false)
        };
        PcDof {
            beta: force / speed,
            f_pc: -force.copysign(v),
            active: force > 0.0,
            saturated,
        }
    }

    /// `E(0)` (J).
    pub fn e0(&self) -> f64 {
        self.e0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn pc(e0: f64, deficit: Deficit, f_max: f64) -> PassivityController {
        PassivityController::new(0.1, e0, deficit, 1e-3, f_max).unwrap()
    }

    #[test]
    fn eq20_21_hand_values() {
        // E = -0.2, v = 2, T = 0.1: β = 0.2 / (4 * 0.1) = 0.5, F = -β v = -1.
        let r = pc(0.0, Deficit::Paper, f64::INFINITY).compute(-0.2, 2.0);
        assert_relative_eq!(r.beta, 0.5, epsilon = 1e-15);
        assert_relative_eq!(r.f_pc, -1.0, epsilon = 1e-15);
        assert!(r.active && !r.saturated);
        // Negative velocity: force flips sign, β stays positive.
        let r = pc(0.0, Deficit::Paper, f64::INFINITY).compute(-0.2, -2.0);
        assert_relative_eq!(r.f_pc, 1.0, epsilon = 1e-15);
        assert_relative_eq!(r.beta, 0.5, epsilon = 1e-15);
        // Passive: nothing.
        assert_eq!(
            pc(0.0, Deficit::Paper, f64::INFINITY).compute(0.0, 2.0),
            PcDof::default()
        );
    }

    #[test]
    fn paper_vs_threshold() {
        // E0 = 0.1, E = -0.3, v = 1, T = 0.1.
        let p = pc(0.1, Deficit::Paper, f64::INFINITY).compute(-0.3, 1.0);
        let t = pc(0.1, Deficit::Threshold, f64::INFINITY).compute(-0.3, 1.0);
        assert_relative_eq!(p.f_pc, -3.0, epsilon = 1e-12); // deficit 0.3
        assert_relative_eq!(t.f_pc, -2.0, epsilon = 1e-12); // deficit 0.2
        // Within the initial storage: both idle.
        assert!(
            !pc(0.1, Deficit::Paper, f64::INFINITY)
                .compute(-0.1, 1.0)
                .active
        );
        assert!(
            !pc(0.1, Deficit::Threshold, f64::INFINITY)
                .compute(-0.05, 1.0)
                .active
        );
    }

    #[test]
    fn dead_zone_zero_subnormal_nan() {
        let c = pc(0.0, Deficit::Paper, f64::INFINITY);
        for v in [0.0, -0.0, 5e-324, -1e-310, 1e-4, f64::NAN] {
            let r = c.compute(-1.0, v);
            assert_eq!((r.beta, r.f_pc, r.active), (0.0, 0.0, false), "v = {v}");
        }
        assert_eq!(c.compute(f64::NAN, 1.0), PcDof::default());
        // Tiny dead zone: needed force overflows -> no action rather than inf.
        let tiny =
            PassivityController::new(1e-3, 0.0, Deficit::Paper, 1e-300, f64::INFINITY).unwrap();
        let r = tiny.compute(-1e10, 1e-300);
        assert!(r.f_pc.is_finite() && r.beta.is_finite() && !r.active);
    }

    #[test]
    fn cap_limits_force() {
        // Needs 0.2 / (1 * 0.1) = 2 N, cap 0.5 N.
        let r = pc(0.0, Deficit::Paper, 0.5).compute(-0.2, 1.0);
        assert_relative_eq!(r.f_pc, -0.5);
        assert_relative_eq!(r.beta, 0.5);
        assert!(r.active && r.saturated);
        let r = pc(0.0, Deficit::Paper, 0.0).compute(-0.2, 1.0);
        assert!(!r.active && r.f_pc == 0.0);
    }

    #[test]
    fn damping_limit_caps_beta_and_keeps_the_sign() {
        // Needs β = 0.2 / (1 * 0.1) = 2; limit 0.5: F = -0.5 at v = 1, +0.5 at v = -1.
        let c = pc(0.0, Deficit::Paper, f64::INFINITY);
        let r = c.compute_limited(-0.2, 1.0, 0.5);
        assert_relative_eq!(r.beta, 0.5);
        assert_relative_eq!(r.f_pc, -0.5);
        assert!(r.active && r.saturated);
        let r = c.compute_limited(-0.2, -1.0, 0.5);
        assert_relative_eq!(r.f_pc, 0.5);
        // Below the limit: eq. (20) unchanged.
        assert_eq!(c.compute_limited(-0.2, 1.0, 3.0), c.compute(-0.2, 1.0));
        // The tighter of the force cap and the limit wins.
        let capped = pc(0.0, Deficit::Paper, 0.3);
        assert_relative_eq!(capped.compute_limited(-0.2, 1.0, 0.5).f_pc, -0.3);
    }

    #[test]
    fn validation_names_fields() {
        let e = PassivityController::new(0.1, -1.0, Deficit::Paper, 1e-3, 1.0).unwrap_err();
        assert!(e.to_string().contains("e0"));
        let e = PassivityController::new(0.1, 0.0, Deficit::Paper, 0.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("v_min"));
        let e = PassivityController::new(0.1, 0.0, Deficit::Paper, 1e-3, f64::NAN).unwrap_err();
        assert!(e.to_string().contains("f_max"));
        assert!(PassivityController::new(0.1, 0.0, Deficit::Paper, 1e-3, f64::INFINITY).is_ok());
    }
}
