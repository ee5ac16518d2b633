//! The base controller's gains `K_Pb`, `K_Db` of eq. (16), scaled from the paper scenario's
//! to another base and another `T_b` so that the base loop keeps the paper scenario's natural
//! frequencies and damping ratios relative to `T_b`.
//!
//! Per axis `i` (x, y, z translation on the base's mass `M_i = m`, then rotation about x, y, z
//! on the diagonal of its inertia about its centre of mass, `M_i = I_ii`), the paper scenario
//! (`scenarios/paper_multirate.toml`: `m = 150 kg`, `I = diag(38, 20, 23) kg m^2`,
//! `T_b = 0.5 s`, `K_Pb = (500, 500, 500, 100, 100, 100)`, `K_Db = (600, 600, 600, 152, 80, 92)`)
//! fixes the dimensionless pair
//!
//! ```text
//!   ω_i T_b = T_b,p sqrt(K_P,p,i / M_p,i),   ζ_i = K_D,p,i / (2 sqrt(K_P,p,i M_p,i)),
//! ```
//!
//! and the gains for a base `M_i` at period `T_b` are the ones with the same pair:
//!
//! ```text
//!   K_P,i = K_P,p,i (M_i / M_p,i) (T_b,p / T_b)^2,   K_D,i = K_D,p,i (M_i / M_p,i) (T_b,p / T_b).
//! ```
//!
//! So `K_D,i T_b / M_i` (2 in the paper scenario: the stability limit of a damper held over
//! `T_b`) is kept too. On the paper's base at 0.5 s the formula gives the paper scenario's
//! gains. `M_i` is the base as the dynamics see it (`crate::BaseBody`: body 0, the base with
//! every link fixed to it); the arm's inertia is not in it, as it is not in the paper's
//! `K_Db T_b / m = 2`.

use crate::BaseBody;

/// The paper scenario's base period (s).
pub const PAPER_T_B_S: f64 = 0.5;
/// The paper scenario's base: mass (kg) and principal inertia (kg m^2).
pub const PAPER_BASE_MASS_KG: f64 = 150.0;
pub const PAPER_BASE_INERTIA_KGM2: [f64; 3] = [38.0, 20.0, 23.0];
/// The paper scenario's `[base] kp` and `kd`.
pub const PAPER_KP: [f64; 6] = [500.0, 500.0, 500.0, 100.0, 100.0, 100.0];
pub const PAPER_KD: [f64; 6] = [600.0, 600.0, 600.0, 152.0, 80.0, 92.0];

/// `K_Pb`, `K_Db` (N/m, N m/rad; N s/m, N m s/rad) for `base` at period `t_b_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseGains {
    pub kp: [f64; 6],
    pub kd: [f64; 6],
}

/// `M_i` per axis: the mass three times, then the inertia's diagonal.
fn axis_inertia(mass: f64, inertia: [f64; 3]) -> [f64; 6] {
    [mass, mass, mass, inertia[0], inertia[1], inertia[2]]
}

/// The scaled gains (see the module's text).
pub fn base_gains(base: &BaseBody, t_b_s: f64) -> BaseGains {
    let paper = axis_inertia(PAPER_BASE_MASS_KG, PAPER_BASE_INERTIA_KGM2);
    let this = axis_inertia(base.mass_kg, base.inertia_kgm2);
    let r = PAPER_T_B_S / t_b_s;
    BaseGains {
        kp: std::array::from_fn(|i| PAPER_KP[i] * (this[i] / paper[i]) * r * r),
        kd: std::array::from_fn(|i| PAPER_KD[i] * (this[i] / paper[i]) * r),
    }
}

/// `(ω_i T_b, ζ_i)` of the gains on `base` at `t_b_s`, per axis: the invariants.
pub fn invariants(g: &BaseGains, base: &BaseBody, t_b_s: f64) -> [(f64, f64); 6] {
    let m = axis_inertia(base.mass_kg, base.inertia_kgm2);
    std::array::from_fn(|i| {
        (
            t_b_s * (g.kp[i] / m[i]).sqrt(),
            g.kd[i] / (2.0 * (g.kp[i] * m[i]).sqrt()),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: BaseBody = BaseBody {
        mass_kg: PAPER_BASE_MASS_KG,
        inertia_kgm2: PAPER_BASE_INERTIA_KGM2,
    };

    #[test]
    fn the_paper_base_gets_the_paper_gains() {
        let g = base_gains(&PAPER, 0.5);
        assert_eq!(g.kp, PAPER_KP);
        assert_eq!(g.kd, PAPER_KD);
    }

    #[test]
    fn another_base_and_period_keep_frequency_times_period_and_damping() {
        let base = BaseBody {
            mass_kg: 40.0,
            inertia_kgm2: [3.0, 5.0, 7.0],
        };
        let reference = invariants(&PAPER_GAINS, &PAPER, 0.5);
        for t_b in [0.5, 0.1, 2.0] {
            let g = base_gains(&base, t_b);
            for (a, b) in invariants(&g, &base, t_b).iter().zip(&reference) {
                assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12);
            }
            // The sampled damper's limit stays where the paper scenario put it.
            assert!((g.kd[0] * t_b / 40.0 - 2.0).abs() < 1e-12);
            assert!((g.kd[4] * t_b / 5.0 - 2.0).abs() < 1e-12);
        }
    }

    const PAPER_GAINS: BaseGains = BaseGains {
        kp: PAPER_KP,
        kd: PAPER_KD,
    };
}
