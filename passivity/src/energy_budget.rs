//! The energy budget of the PC: how much energy the base-controller port may still deliver
//! (eq. 17 and an extension of it that is not in the paper).

use serde::{Deserialize, Serialize};

/// What the PC compares the observed energy with (`[passivity] budget`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Budget {
    /// `"none"`: eqs. (17)-(20) as printed: the port may deliver `E(0)` (`e0`, per dof) plus
    /// what it absorbed; the PC acts when `E_obs(k) < −E(0)`.
    #[default]
    None,
    /// `"spring"`: `E(0)` is what the base controller's spring holds at the start, and the
    /// energy the port may still deliver is bounded at every period by what the spring holds
    /// then ([`spring_budget`]). Not in the paper.
    Spring,
}

/// One period of the spring budget `B` of one dof (J): the energy the base-controller port may
/// still deliver without being active.
///
/// `B(k) = min(B(k−1) + ΔE_obs(k), H(k))`, `B(−1) = H(0) = E(0)`, with
/// `ΔE_obs(k)` the energy the port absorbed over the period (eq. 19, absorbed positive, PC
/// included) and `H(k) = ½ K_P Δx_b(k)²` the energy stored in the base controller's spring
/// (eq. 16's `K_Pb`, per dof, small-angle for rotations).
///
/// Why: a PD controller `F_b = K_P Δx − K_D ẋ` is a spring and a damper. Of the energy its port
/// absorbs, the damper's share is dissipated and the spring's is stored; the spring can give
/// back at most what it holds. So the energy the controller can still deliver passively is
/// at most `E(0) + E_obs(k)` (eq. 17's bound) and at most `H(k)`; the recursion keeps the
/// largest value consistent with both at every period, forgetting the dissipated share as
/// it happens. The PC acts when `B(k) < 0` and dissipates `−B(k)`, which brings `B` back to 0
/// (`E_obs` to `−E(0)` while the bound has not cut in).
///
/// Eq. (17) still holds: the minimum only removes energy, so `B(k) ≤ E(0) + E_obs(k)`, and
/// `B ≥ 0` gives `E_obs(k) ≥ −E(0)`. What the bound adds: once the base has converged the
/// spring holds almost nothing, so energy that the sampled loop injects (the held damper on a
/// slow oscillation) must be dissipated at once instead of being paid for from the initial
/// storage or from what the damper absorbed long ago.
pub fn spring_budget(previous: f64, absorbed: f64, stored: f64) -> f64 {
    (previous + absorbed).min(stored)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_is_capped_by_the_spring_and_spent_by_activity() {
        // Start: B(-1) = H(0) = 2.5 J, nothing absorbed yet.
        let b = spring_budget(2.5, 0.0, 2.5);
        assert_eq!(b, 2.5);
        // The port absorbs 0.5 J (damping) while the spring discharges to 1 J: capped.
        let b = spring_budget(b, 0.5, 1.0);
        assert_eq!(b, 1.0);
        // The port delivers 0.25 J while the spring holds 0.9 J: spent, below the cap.
        let b = spring_budget(b, -0.25, 0.9);
        assert_eq!(b, 0.75);
        // The spring is empty and the loop injects 1 mJ: the budget is overdrawn.
        let b = spring_budget(b, -0.001, 0.0);
        assert_eq!(b, 0.0);
        assert_eq!(spring_budget(b, -0.001, 0.0), -0.001);
    }
}
