//! Passivity observer (PO), eq. (19), for one degree of freedom of the port `(F_b, ẋ_b)`.

use crate::error::{PassivityError, require_positive};
use serde::{Deserialize, Serialize};

/// Which samples the observer correlates (both count absorbed energy positive).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EnergySampling {
    /// `"paper"`, eq. (19): `−F_b(k) ẋ(k) T_m − F_pc,applied(k−1) ẋ(k−1) T_m`. A damper
    /// `F_b = −d ẋ` on the port never decreases `E_obs`. It books the velocity at the start of
    /// a period as if it lasted the whole period, so it misses what the held force does to the
    /// velocity within the period: a held damper is credited about `d ẋ² T_m` per period
    /// whatever the velocity does next, and on the paper scenario the port's true work (the
    /// plant's `e_true`) falls below `E_obs` by a few mJ over 120 s (README, "Energy budget").
    #[default]
    Paper,
    /// `"exact"`: the work of the forces held over the previous period, from the base
    /// displacement over that period: `−(F_b(k−1) + F_pc,applied(k−1)) · Δx_b(k−1 → k)`.
    /// For a force held constant over the period this is exactly `−∫ F ẋ dt`, whatever the
    /// velocity did inside it, so nothing is credited that did not happen. Not in the paper.
    /// `Δx_b` is `[p(k) − p(k−1); φ]` with `R(k) = exp([φ]×) R(k−1)` (world), the caller's
    /// business (see `PassivityUnit`, which also corrects `φ` to `∫ ω dt` to third order); on
    /// the paper robot it matches the plant's true work to 2e-15 J per period
    /// (`sim/tests/energy_accounting.rs`).
    Exact,
}

/// Energy observed at one dof of the base-controller port, run every `T_m`.
///
/// SIGN: energy ABSORBED by the controller side of the port counts positive. `F_b` is the
/// wrench the base controller applies TO the base, so `F_b ẋ_b` is power the controller
/// delivers; the paper's eq. (19) as printed adds `+F_b ẋ_b T` (which would make a pure
/// damper look active), i.e. it reads `F_b` as the force the base exerts on the controller.
/// Here, equivalently:
///
/// `E_obs(k) = E_obs(k−1) − F_b(k) ẋ_b(k) T_m − F_pc,applied(k−1) ẋ_b(k−1) T_m`
/// ([`EnergySampling::Paper`]; see [`EnergySampling::Exact`] for the alternative)
///
/// The last term is the energy the PC absorbed during the previous sample; with a PC force
/// `−β ẋ` applied at the fast rate it equals `+β(k−1) ẋ_b(k−1)² T_m` as in eq. (19). The
/// caller passes the PC force that actually reached the actuators (possibly held, capped or
/// zero), so un-dissipated deficit stays visible and is carried over. A pure damper
/// (`F_b = −d ẋ`) never decreases `E_obs`; the port is passive while `E_obs ≥ −E(0)`
/// (eq. 17). `E_obs` starts at 0 and `ẋ_b(−1) = F_b(−1) = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassivityObserver {
    t_m: f64,
    sampling: EnergySampling,
    energy: f64,
    pc_energy: f64,
    v_prev: f64,
    f_prev: f64,
}

impl PassivityObserver {
    /// `t_m` = fast sample period (s), positive and finite (error field `t_m`).
    pub fn new(t_m: f64, sampling: EnergySampling) -> Result<Self, PassivityError> {
        require_positive("t_m", t_m)?;
        Ok(Self {
            t_m,
            sampling,
            energy: 0.0,
            pc_energy: 0.0,
            v_prev: 0.0,
            f_prev: 0.0,
        })
    }

    /// One sample of eq. (19); returns the new `E_obs` in J (N m · rad = J for rotation dofs).
    ///
    /// `f` = controller force/torque on the base (this dof, without PC) held from now on,
    /// `v` = base velocity now, `dx` = base displacement over the previous period (m or rad;
    /// read by [`EnergySampling::Exact`] only), `f_pc_applied_prev` = PC force applied during
    /// the previous period. A non-finite input or an overflowing energy returns an error (dof
    /// reported as 0) and leaves the state unchanged.
    pub fn update(
        &mut self,
        f: f64,
        v: f64,
        dx: f64,
        f_pc_applied_prev: f64,
    ) -> Result<f64, PassivityError> {
        self.update_applied(f, v, dx, None, f_pc_applied_prev)
    }

    /// [`Self::update`] where the exact sampling books `f_b_applied_prev`, the base wrench the
    /// plant reports it held over the last period, instead of the `f` this observer was given
    /// one period ago (`None`: that one). The two differ when a base command was lost or late
    /// on one of its two ways (to the plant, to the observer): the observer then books the
    /// work the base actually received. The paper's sampling books `f` (eq. 19 as printed).
    pub fn update_applied(
        &mut self,
        f: f64,
        v: f64,
        dx: f64,
        f_b_applied_prev: Option<f64>,
        f_pc_applied_prev: f64,
    ) -> Result<f64, PassivityError> {
        if let Some(value) = f_b_applied_prev.filter(|x| !x.is_finite()) {
            return Err(PassivityError::NonFiniteInput {
                input: "f_b_applied_prev",
                dof: 0,
                value,
            });
        }
        for (input, value) in [
            ("f_b", f),
            ("xdot_b", v),
            ("dx_b", dx),
            ("f_pc_applied_prev", f_pc_applied_prev),
        ] {
            if !value.is_finite() {
                return Err(PassivityError::NonFiniteInput {
                    input,
                    dof: 0,
                    value,
                });
            }
        }
        let (port, pc) = match self.sampling {
            EnergySampling::Paper => (
                -f * v * self.t_m,
                -f_pc_applied_prev * self.v_prev * self.t_m,
            ),
            EnergySampling::Exact => (
                -f_b_applied_prev.unwrap_or(self.f_prev) * dx,
                -f_pc_applied_prev * dx,
            ),
        };
        let energy = self.energy + port + pc;
        let pc_energy = self.pc_energy + pc;
        if !energy.is_finite() || !pc_energy.is_finite() {
            return Err(PassivityError::EnergyOverflow {
                dof: 0,
                value: energy,
            });
        }
        self.energy = energy;
        self.pc_energy = pc_energy;
        self.v_prev = v;
        self.f_prev = f;
        Ok(energy)
    }

    /// Current `E_obs`.
    pub fn energy(&self) -> f64 {
        self.energy
    }

    /// Cumulative energy absorbed by the PC (included in [`Self::energy`]).
    pub fn pc_energy(&self) -> f64 {
        self.pc_energy
    }

    /// Sample period `T_m`.
    pub fn t_m(&self) -> f64 {
        self.t_m
    }

    /// Which correlation is used.
    pub fn sampling(&self) -> EnergySampling {
        self.sampling
    }

    /// Back to `E_obs = 0`, `ẋ(−1) = F_b(−1) = 0`.
    pub fn reset(&mut self) {
        self.energy = 0.0;
        self.pc_energy = 0.0;
        self.v_prev = 0.0;
        self.f_prev = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Deterministic velocity sequence with sign changes and exact zeros.
    fn vel(k: usize) -> f64 {
        if k.is_multiple_of(17) {
            0.0
        } else {
            (0.37 * k as f64).sin() * 2.0 + (0.05 * k as f64).cos() * 0.3
        }
    }

    #[test]
    fn hand_computed_sequence() {
        // T = 0.5; (f, v, f_pc_prev) -> E
        // k0: (2, 1, 9)   : 9 ignored since v(-1)=0   E = 0 - 2*1*0.5          = -1
        // k1: (-1, 2, -1) : PC term +1*1*0.5 = 0.5    E = -1 + 1 + 0.5         = 0.5
        // k2: (4, -1, 3)  : PC term -3*2*0.5 = -3     E = 0.5 + 2 - 3          = -0.5
        let mut o = PassivityObserver::new(0.5, EnergySampling::Paper).unwrap();
        assert_relative_eq!(o.update(2.0, 1.0, 7.0, 9.0).unwrap(), -1.0);
        assert_relative_eq!(o.update(-1.0, 2.0, 7.0, -1.0).unwrap(), 0.5);
        assert_relative_eq!(o.update(4.0, -1.0, 7.0, 3.0).unwrap(), -0.5);
        assert_relative_eq!(o.pc_energy(), -2.5);
        o.reset();
        assert_eq!(o.energy(), 0.0);
    }

    #[test]
    fn exact_hand_computed_sequence() {
        // (f, v, dx, f_pc_prev) -> E = E - (f_prev + f_pc_prev) * dx; v is not read.
        // k0: (2, 1, 0.3, 9)    : f_prev = 0   E = 0 - (0 + 9) * 0.3        = -2.7
        // k1: (-1, 2, 0.5, -1)  : f_prev = 2   E = -2.7 - (2 - 1) * 0.5     = -3.2
        // k2: (4, -1, -0.2, 3)  : f_prev = -1  E = -3.2 - (-1 + 3) * (-0.2) = -2.8
        let mut o = PassivityObserver::new(0.5, EnergySampling::Exact).unwrap();
        let eps = 1e-12;
        assert_relative_eq!(o.update(2.0, 1.0, 0.3, 9.0).unwrap(), -2.7, epsilon = eps);
        assert_relative_eq!(o.update(-1.0, 2.0, 0.5, -1.0).unwrap(), -3.2, epsilon = eps);
        assert_relative_eq!(o.update(4.0, -1.0, -0.2, 3.0).unwrap(), -2.8, epsilon = eps);
        assert_relative_eq!(o.pc_energy(), -2.7 + 0.5 + 0.6, epsilon = 1e-12);
    }

    /// A damper held over the period while the velocity reverses inside it: the paper's
    /// sampling credits `d v0² T` of dissipation, the exact one books what happened.
    #[test]
    fn exact_sampling_sees_a_held_damper_inject_energy() {
        let (d, t) = (10.0, 0.1);
        // v(t) = v0 - a t over the period, reversing at t = 0.05.
        let (v0, a) = (1.0, 20.0);
        let dx = v0 * t - 0.5 * a * t * t; // = 0: the base came back where it started
        let f = -d * v0;
        let mut paper = PassivityObserver::new(t, EnergySampling::Paper).unwrap();
        let mut exact = PassivityObserver::new(t, EnergySampling::Exact).unwrap();
        let e_paper = paper.update(f, v0, 0.0, 0.0).unwrap();
        exact.update(f, v0, 0.0, 0.0).unwrap();
        let e_exact = exact.update(0.0, v0 - a * t, dx, 0.0).unwrap();
        assert_relative_eq!(e_paper, d * v0 * v0 * t); // 1 J credited
        assert_relative_eq!(e_exact, 0.0, epsilon = 1e-15); // no net work was done
    }

    #[test]
    fn damper_never_decreases_energy() {
        let mut o = PassivityObserver::new(1e-3, EnergySampling::Paper).unwrap();
        let d = 50.0;
        let mut prev = 0.0;
        let mut changed_sign = 0;
        for k in 0..20_000 {
            let v = vel(k);
            if k > 0 && v * vel(k - 1) < 0.0 {
                changed_sign += 1;
            }
            let e = o.update(-d * v, v, 0.0, 0.0).unwrap();
            assert!(e >= prev, "damper decreased E_obs at k={k}: {prev} -> {e}");
            prev = e;
        }
        assert!(changed_sign > 100 && prev > 0.0);
    }

    #[test]
    fn spring_is_bounded_and_oscillates() {
        // x = A sin(ωt), v = Aω cos(ωt), F = -k x  ->  E_obs ≈ ½ k x² ∈ [0, ½ k A²].
        let (k_s, a, w, t) = (100.0, 0.1, std::f64::consts::TAU, 1e-3);
        let e_max = 0.5 * k_s * a * a;
        let mut o = PassivityObserver::new(t, EnergySampling::Paper).unwrap();
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        let mut crossings = 0;
        let mut above = false;
        for i in 0..10_000 {
            let s = i as f64 * t;
            let e = o
                .update(-k_s * a * (w * s).sin(), a * w * (w * s).cos(), 0.0, 0.0)
                .unwrap();
            lo = lo.min(e);
            hi = hi.max(e);
            if (e > 0.5 * e_max) != above {
                above = !above;
                crossings += 1;
            }
        }
        assert!(
            lo > -0.02 * e_max && hi < 1.02 * e_max && hi > 0.98 * e_max,
            "{lo} {hi}"
        );
        assert!(
            crossings >= 38,
            "E_obs must go up and down twice per period: {crossings}"
        );
    }

    #[test]
    fn active_element_decreases_energy() {
        let mut o = PassivityObserver::new(1e-3, EnergySampling::Paper).unwrap();
        let mut prev = 0.0;
        for k in 0..5_000 {
            let v = vel(k);
            let e = o.update(10.0 * v, v, 0.0, 0.0).unwrap();
            assert!(e <= prev);
            if v != 0.0 {
                assert!(e < prev);
            }
            prev = e;
        }
        assert!(prev < 0.0);
    }

    #[test]
    fn non_finite_input_is_rejected_without_state_change() {
        let mut o = PassivityObserver::new(1e-3, EnergySampling::Paper).unwrap();
        o.update(1.0, -1.0, 0.0, 0.0).unwrap();
        let before = o;
        assert!(matches!(
            o.update(f64::NAN, 1.0, 0.0, 0.0),
            Err(PassivityError::NonFiniteInput { input: "f_b", .. })
        ));
        assert!(matches!(
            o.update(1.0, f64::INFINITY, 0.0, 0.0),
            Err(PassivityError::NonFiniteInput {
                input: "xdot_b",
                ..
            })
        ));
        assert!(matches!(
            o.update(1.0, 1.0, f64::NAN, 0.0),
            Err(PassivityError::NonFiniteInput { input: "dx_b", .. })
        ));
        assert!(o.update(f64::MAX, -f64::MAX, 0.0, 0.0).is_err());
        assert_eq!(o, before);
        assert!(PassivityObserver::new(0.0, EnergySampling::Paper).is_err());
        assert!(PassivityObserver::new(f64::NAN, EnergySampling::Exact).is_err());
    }
}
