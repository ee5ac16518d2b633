//! PO + PC on the 6-dof base port `(F_b, ẋ_b)`, each dof separately (eq. 18), every `T_m`.

use crate::config::PassivityConfig;
use crate::damping_limit::{beta_max, edge_gain, joint_scale};
use crate::energy_budget::{Budget, spring_budget};
use crate::error::PassivityError;
use crate::passivity_controller::{Deficit, PassivityController};
use crate::passivity_observer::{EnergySampling, PassivityObserver};
use crate::pc_application::PcApplication;
use nalgebra::{Matrix6, Vector6};

/// What the port shows in one period `k`. Dof order `[x, y, z, rx, ry, rz]`, world.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PortSample {
    /// Base-controller wrench applied to the base (at its CoM), without PC, held from now on.
    pub f_b: Vector6<f64>,
    /// Base twist `[v_com; ω]` now.
    pub xdot_b: Vector6<f64>,
    /// Base displacement over the previous period `[Δp; φ]` (m, rad; `R(k) = exp([φ]×) R(k−1)`),
    /// read by `sampling = "exact"` only.
    pub dx_b: Vector6<f64>,
    /// PC wrench that actually acted on the base during the previous period.
    pub f_pc_applied_prev: Vector6<f64>,
    /// Base-controller wrench that actually acted on the base during the previous period, as
    /// the plant reports it (`PlantState::base_applied`); read by `sampling = "exact"` in
    /// place of the `f_b` of the previous sample. `None`: that one.
    pub f_b_applied_prev: Option<Vector6<f64>>,
    /// Energy the base controller's spring holds now, `½ K_P Δx_b(k)²` per dof (J), read by
    /// `budget = "spring"` only.
    pub stored: Vector6<f64>,
    /// The base's mobility with the arm's joints free, `A = (H⁻¹)_bb` now
    /// ([`crate::BaseMobility`]), read by the damping limit (`beta_limit`) only; required then.
    pub mobility: Option<Matrix6<f64>>,
}

/// Result of one [`PortPassivity::step`]. Dof order `[x, y, z, rx, ry, rz]`, world.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PcOutput {
    /// `E_obs(k)` per dof (J), eq. (19) with the absorbed-positive sign.
    pub e_obs: Vector6<f64>,
    /// Energy the port may still deliver before the PC acts (J): `E(0) + E_obs(k)` without a
    /// budget (eq. 17), the spring budget `B(k)` with one ([`spring_budget`]).
    pub budget: Vector6<f64>,
    /// `β(k)` per dof (eq. 20), zero when disabled.
    pub beta: Vector6<f64>,
    /// `F_pc(k) = −β ẋ` (eq. 21), `[f; n]` to add to the base wrench, zero when disabled.
    pub f_pc: Vector6<f64>,
    /// The PC requests a non-zero force on this dof.
    pub active: [bool; 6],
    /// The force cap or the damping limit limited this dof; the remaining deficit is carried
    /// over.
    pub saturated: [bool; 6],
    /// The damping limit `β_max` per dof this period (`c · 2 M_i / T_m`,
    /// [`crate::damping_limit`]); `+∞` without a limit or in a period the PC does not act
    /// (then it is not computed).
    pub beta_max: Vector6<f64>,
}

/// Passivity observer and controller on the base-controller port.
///
/// Per fast tick `k`, with `F_b` the (held) base-controller wrench WITHOUT the PC force:
/// 1. `out = step(&PortSample { f_b: F_b(k), xdot_b: ẋ(k), f_pc_applied_prev, .. })?`
/// 2. `F_pc_applied(k)`: `out.f_pc` at the fast rate, or sampled every `n` ticks and held
/// 3. command `F_b(k) + F_pc_applied(k)` to the base (eq. 22); keep `F_pc_applied(k)`.
///
/// Non-finite inputs, or energies that would overflow, return an error and leave all six
/// dofs unchanged (no partial update); for finite inputs `f_pc` is always finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortPassivity {
    enabled: bool,
    application: PcApplication,
    budget_kind: Budget,
    /// `E(0)` per dof for `budget = "none"`.
    e0: [f64; 6],
    observers: [PassivityObserver; 6],
    controllers: [PassivityController; 6],
    /// `B(k−1)` per dof (spring budget), `None` before the first period (then `B(−1) = H(0)`).
    budget: Option<[f64; 6]>,
    /// `T_m` (s), for the damping limit.
    t_m: f64,
    /// The damping limit's fraction `c`, `None` for eq. (20) as printed.
    limit: Option<f64>,
    /// The damper's stability edge `g` for the PC loop's delay ([`edge_gain`]; 2 without).
    edge: f64,
}

impl PortPassivity {
    /// Validates `config` (errors name the field) and `t_m` (fast period, s).
    pub fn new(config: &PassivityConfig, t_m: f64) -> Result<Self, PassivityError> {
        config.validate()?;
        let observer = PassivityObserver::new(t_m, config.sampling)?;
        // With the spring budget the controller is fed `B(k)` and acts below 0.
        let (e0, deficit) = match config.budget {
            Budget::None => (config.e0, config.deficit),
            Budget::Spring => ([0.0; 6], Deficit::Threshold),
        };
        let make = |i: usize| {
            PassivityController::new(t_m, e0[i], deficit, config.v_min(i), config.f_max(i))
        };
        let controllers = [make(0)?, make(1)?, make(2)?, make(3)?, make(4)?, make(5)?];
        Ok(Self {
            enabled: config.enabled,
            application: config.application,
            budget_kind: config.budget,
            e0: config.e0,
            observers: [observer; 6],
            controllers,
            budget: None,
            t_m,
            limit: config.limit_fraction(),
            edge: edge_gain(0),
        })
    }

    /// One fast tick: PO (eq. 19), the budget, then, if enabled, PC (eqs. 20-21) within the
    /// sampled damper's limit when one is configured ([`crate::damping_limit`]), from the
    /// sample's `mobility`.
    pub fn step(&mut self, s: &PortSample) -> Result<PcOutput, PassivityError> {
        self.step_with(s, || {
            Err(PassivityError::NoMobility {
                reason: "which the sample does not carry",
            })
        })
    }

    /// [`Self::step`] where the mobility, if the sample carries none, is asked of `mobility`,
    /// and only in a period in which the limited PC acts on some dof (the mass matrix is then
    /// computed only when it is read; the result is the same).
    pub fn step_with(
        &mut self,
        s: &PortSample,
        mobility: impl FnOnce() -> Result<Matrix6<f64>, PassivityError>,
    ) -> Result<PcOutput, PassivityError> {
        for (input, v) in [
            ("f_b", &s.f_b),
            ("xdot_b", &s.xdot_b),
            ("dx_b", &s.dx_b),
            ("f_pc_applied_prev", &s.f_pc_applied_prev),
            ("stored", &s.stored),
        ] {
            if let Some((dof, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(PassivityError::NonFiniteInput { input, dof, value });
            }
        }
        if let Some(f) = &s.f_b_applied_prev
            && let Some((dof, &value)) = f.iter().enumerate().find(|(_, x)| !x.is_finite())
        {
            return Err(PassivityError::NonFiniteInput {
                input: "f_b_applied_prev",
                dof,
                value,
            });
        }
        // Update a copy so that an overflow on one dof, or a missing mobility, leaves every
        // dof untouched.
        let mut observers = self.observers;
        // B(-1) = H(0): the spring's charge at the start is E(0).
        let mut budget = self.budget.unwrap_or(s.stored.into());
        let mut out = PcOutput {
            beta_max: Vector6::repeat(f64::INFINITY),
            ..PcOutput::default()
        };
        for (i, o) in observers.iter_mut().enumerate() {
            let before = o.energy();
            let e = o
                .update_applied(
                    s.f_b[i],
                    s.xdot_b[i],
                    s.dx_b[i],
                    s.f_b_applied_prev.map(|f| f[i]),
                    s.f_pc_applied_prev[i],
                )
                .map_err(|e| e.at_dof(i))?;
            out.e_obs[i] = e;
            out.budget[i] = match self.budget_kind {
                Budget::None => self.e0[i] + e,
                Budget::Spring => spring_budget(budget[i], e - before, s.stored[i]),
            };
            budget[i] = out.budget[i];
        }
        if self.enabled {
            let level = |i: usize| match self.budget_kind {
                Budget::None => out.e_obs[i],
                Budget::Spring => out.budget[i],
            };
            let levels = Vector6::from_fn(|i, _| level(i));
            let pc = |max: &Vector6<f64>, out: &mut PcOutput| {
                for (i, c) in self.controllers.iter().enumerate() {
                    let r = c.compute_limited(levels[i], s.xdot_b[i], max[i]);
                    out.beta[i] = r.beta;
                    out.f_pc[i] = r.f_pc;
                    out.active[i] = r.active;
                    out.saturated[i] = r.saturated;
                }
            };
            pc(&Vector6::repeat(f64::INFINITY), &mut out);
            // The limit only lowers the force of a dof that acts: nothing to limit otherwise.
            if let Some(c) = self.limit
                && out.active.iter().any(|a| *a)
            {
                let a = match s.mobility {
                    Some(a) => a,
                    None => mobility()?,
                };
                if !a.iter().all(|x| x.is_finite()) {
                    return Err(PassivityError::NoMobility {
                        reason: "which is not finite",
                    });
                }
                let max = beta_max(&a, self.t_m, c, self.edge);
                pc(&max, &mut out);
                out.beta_max = max;
                let scale = joint_scale(&out.beta, &a, self.t_m, c, self.edge);
                if scale < 1.0 {
                    out.beta *= scale;
                    out.f_pc *= scale;
                    for (sat, active) in out.saturated.iter_mut().zip(out.active) {
                        *sat |= active;
                    }
                }
            }
        }
        self.observers = observers;
        self.budget = Some(budget);
        Ok(out)
    }

    /// Current `E_obs` per dof.
    pub fn energy(&self) -> Vector6<f64> {
        Vector6::from_fn(|i, _| self.observers[i].energy())
    }

    /// Cumulative energy absorbed by the PC per dof (part of [`Self::energy`]).
    pub fn pc_energy(&self) -> Vector6<f64> {
        Vector6::from_fn(|i, _| self.observers[i].pc_energy())
    }

    /// Whether the PC acts (the observer always runs).
    pub fn enabled(&self) -> bool {
        self.enabled
    }

    /// Switches the PC on/off without touching the observer.
    pub fn set_enabled(&mut self, enabled: bool) {
        self.enabled = enabled;
    }

    /// The configured eq. (22) mode, for the caller's scheduling.
    pub fn application(&self) -> PcApplication {
        self.application
    }

    /// The same port for a PC loop whose force reaches the base `periods` periods after the
    /// state it was computed from (the configured delays of the state and PC channels): the
    /// damping limit's edge is then [`edge_gain`]`(periods)` instead of 2.
    pub fn with_loop_delay(mut self, periods: u32) -> Self {
        self.edge = edge_gain(periods);
        self
    }

    /// The damping limit's fraction `c` ([`crate::damping_limit`]), `None` without a limit.
    pub fn beta_limit(&self) -> Option<f64> {
        self.limit
    }

    /// The configured budget.
    pub fn budget_kind(&self) -> Budget {
        self.budget_kind
    }

    /// The configured observer correlation.
    pub fn sampling(&self) -> EnergySampling {
        self.observers[0].sampling()
    }

    /// Observers back to zero energy, the spring budget to its start.
    pub fn reset(&mut self) {
        for o in &mut self.observers {
            o.reset();
        }
        self.budget = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Eq. (20) as printed (no limit), so that the hand sequences are the paper's.
    fn cfg() -> PassivityConfig {
        PassivityConfig {
            application: PcApplication::FastRate,
            beta_limit: f64::INFINITY,
            ..PassivityConfig::default()
        }
    }

    fn x_only(x: f64) -> Vector6<f64> {
        Vector6::new(x, 0.0, 0.0, 0.0, 0.0, 0.0)
    }

    /// A paper-sampling period: force, velocity, PC force of the previous period.
    fn step3(
        p: &mut PortPassivity,
        f_b: &Vector6<f64>,
        xdot_b: &Vector6<f64>,
        f_pc_applied_prev: &Vector6<f64>,
    ) -> Result<PcOutput, PassivityError> {
        p.step(&PortSample {
            f_b: *f_b,
            xdot_b: *xdot_b,
            f_pc_applied_prev: *f_pc_applied_prev,
            ..PortSample::default()
        })
    }

    /// 1-dof (x) hand sequence, T = 0.1, E0 = 0, Paper, no cap, PC applied at fast rate:
    /// k | F_b |  v  | F_pc(k-1) | E_obs                         | β      | F_pc
    /// 0 |  2  |  1  |  0        | 0 - 2*1*.1 = -0.2             | 2      | -2
    /// 1 | -1  | 0.5 | -2 (v=1)  | -0.2 + 0.05 + 0.2 = 0.05      | 0      | 0
    /// 2 |  3  | -.5 |  0        | 0.05 + 0.15 = 0.2             | 0      | 0
    /// 3 |  3  |  2  |  0        | 0.2 - 0.6 = -0.4              | 1      | -2
    /// 4 |  0  |  0  | -2 (v=2)  | -0.4 + 0.4 = 0                | 0      | 0
    #[test]
    fn hand_computed_sequence() {
        let mut p = PortPassivity::new(&cfg(), 0.1).unwrap();
        let seq = [
            (2.0, 1.0, -0.2, 2.0, -2.0),
            (-1.0, 0.5, 0.05, 0.0, 0.0),
            (3.0, -0.5, 0.2, 0.0, 0.0),
            (3.0, 2.0, -0.4, 1.0, -2.0),
            (0.0, 0.0, 0.0, 0.0, 0.0),
        ];
        let mut applied = Vector6::zeros();
        for (k, &(f, v, e, beta, fpc)) in seq.iter().enumerate() {
            let out = step3(&mut p, &x_only(f), &x_only(v), &applied).unwrap();
            assert_relative_eq!(out.e_obs[0], e, epsilon = 1e-12);
            assert_relative_eq!(out.beta[0], beta, epsilon = 1e-12);
            assert_relative_eq!(out.f_pc[0], fpc, epsilon = 1e-12);
            assert_eq!(out.active[0], fpc != 0.0, "k = {k}");
            assert_eq!(out.e_obs.rows(1, 5).amax(), 0.0);
            applied = out.f_pc;
        }
    }

    #[test]
    fn zero_velocity_carries_deficit_over() {
        let mut p = PortPassivity::new(&cfg(), 0.1).unwrap();
        // Active step: E = -0.2 at v = 1 ... but pretend the PC could not act (applied = 0),
        // then the base stalls at exactly zero / subnormal speed.
        let out = step3(&mut p, &x_only(2.0), &x_only(1.0), &Vector6::zeros()).unwrap();
        assert_relative_eq!(out.e_obs[0], -0.2, epsilon = 1e-15);
        for v in [0.0, 5e-324, -2e-310, 0.0] {
            let out = step3(&mut p, &x_only(2.0), &x_only(v), &Vector6::zeros()).unwrap();
            assert!(out.f_pc.iter().all(|x| *x == 0.0) && out.beta.iter().all(|x| *x == 0.0));
            assert!(!out.active[0]);
            assert!(out.e_obs[0] < -0.19); // deficit still there
        }
        // Motion resumes: v = 1, F_b = 0: the whole deficit is dissipated in one sample.
        let e = p.energy()[0];
        let out = step3(&mut p, &Vector6::zeros(), &x_only(1.0), &Vector6::zeros()).unwrap();
        assert_relative_eq!(out.e_obs[0], e, epsilon = 1e-15);
        assert_relative_eq!(out.f_pc[0], e / 0.1, epsilon = 1e-12);
        let out = step3(&mut p, &Vector6::zeros(), &x_only(1.0), &out.f_pc).unwrap();
        assert_relative_eq!(out.e_obs[0], 0.0, epsilon = 1e-12);
        assert!(out.f_pc[0].abs() < 1e-9);
    }

    #[test]
    fn cap_carries_undissipated_deficit_over() {
        // Deficit 0.2 at v = 1, T = 0.1 needs 2 N; cap 1 N: dissipated over two samples.
        let c = PassivityConfig {
            f_max_linear: 1.0,
            ..cfg()
        };
        let mut p = PortPassivity::new(&c, 0.1).unwrap();
        let out = step3(&mut p, &x_only(2.0), &x_only(1.0), &Vector6::zeros()).unwrap();
        assert_relative_eq!(out.f_pc[0], -1.0);
        assert!(out.saturated[0]);
        let out = step3(&mut p, &Vector6::zeros(), &x_only(1.0), &out.f_pc).unwrap();
        assert_relative_eq!(out.e_obs[0], -0.1, epsilon = 1e-12); // only 0.1 J was absorbed
        assert_relative_eq!(out.f_pc[0], -1.0, epsilon = 1e-12);
        let out = step3(&mut p, &Vector6::zeros(), &x_only(1.0), &out.f_pc).unwrap();
        assert_relative_eq!(out.e_obs[0], 0.0, epsilon = 1e-12);
        assert!(out.f_pc[0].abs() < 1e-9);
        assert_relative_eq!(p.pc_energy()[0], 0.2, epsilon = 1e-12);
        // Angular cap is separate.
        let c = PassivityConfig {
            f_max_angular: 0.5,
            ..cfg()
        };
        let mut p = PortPassivity::new(&c, 0.1).unwrap();
        let f = Vector6::new(2.0, 0.0, 0.0, 2.0, 0.0, 0.0);
        let v = Vector6::new(1.0, 0.0, 0.0, 1.0, 0.0, 0.0);
        let out = step3(&mut p, &f, &v, &Vector6::zeros()).unwrap();
        assert_relative_eq!(out.f_pc[0], -2.0, epsilon = 1e-12);
        assert_relative_eq!(out.f_pc[3], -0.5, epsilon = 1e-12);
    }

    #[test]
    fn disabled_still_observes() {
        let c = PassivityConfig {
            enabled: false,
            ..cfg()
        };
        let mut p = PortPassivity::new(&c, 1e-3).unwrap();
        let mut out = PcOutput::default();
        for k in 0..1000 {
            let v = Vector6::repeat((k as f64 * 0.01).sin());
            out = step3(&mut p, &(v * 3.0), &v, &Vector6::zeros()).unwrap(); // active element
        }
        assert!(out.e_obs.iter().all(|e| *e < -1.0));
        assert_eq!(out.f_pc, Vector6::zeros());
        assert_eq!(out.beta, Vector6::zeros());
        assert!(!out.active.iter().any(|a| *a));
        p.set_enabled(true);
        let out = step3(
            &mut p,
            &Vector6::zeros(),
            &Vector6::repeat(1.0),
            &Vector6::zeros(),
        )
        .unwrap();
        assert!(out.active.iter().all(|a| *a));
    }

    #[test]
    fn paper_vs_threshold_restore_levels() {
        for (deficit, level) in [(Deficit::Paper, 0.0), (Deficit::Threshold, -0.1)] {
            let c = PassivityConfig {
                e0: [0.1; 6],
                deficit,
                ..cfg()
            };
            let mut p = PortPassivity::new(&c, 0.1).unwrap();
            let out = step3(&mut p, &x_only(3.0), &x_only(1.0), &Vector6::zeros()).unwrap();
            assert_relative_eq!(out.e_obs[0], -0.3, epsilon = 1e-12);
            let out = step3(&mut p, &Vector6::zeros(), &x_only(1.0), &out.f_pc).unwrap();
            assert_relative_eq!(out.e_obs[0], level, epsilon = 1e-12);
            assert!(out.f_pc[0].abs() < 1e-9); // at most round-off is left
        }
    }

    #[test]
    fn spring_budget_starts_at_the_spring_charge_and_is_capped_by_it() {
        let c = PassivityConfig {
            budget: Budget::Spring,
            deficit: Deficit::Threshold,
            ..cfg()
        };
        let none = PassivityConfig {
            e0: [1.0; 6],
            deficit: Deficit::Threshold,
            ..cfg()
        };
        let sample = |f: f64, stored: f64| PortSample {
            f_b: x_only(f),
            xdot_b: x_only(1.0),
            stored: x_only(stored),
            ..PortSample::default()
        };
        let mut p = PortPassivity::new(&c, 0.1).unwrap();
        let mut q = PortPassivity::new(&none, 0.1).unwrap();
        // k0: the spring holds 1 J, the port delivers 0.2 J: B = 1 - 0.2.
        let out = p.step(&sample(2.0, 1.0)).unwrap();
        assert_relative_eq!(out.budget[0], 0.8, epsilon = 1e-15);
        assert!(!out.active[0]);
        // k1: it delivers 0.3 J and the spring holds 0.1 J: B = min(0.5, 0.1).
        let out = p.step(&sample(3.0, 0.1)).unwrap();
        assert_relative_eq!(out.budget[0], 0.1, epsilon = 1e-15);
        // k2: 0.3 J more: B = -0.2, the PC dissipates 0.2 J at 1 m/s in 0.1 s: F = -2 N.
        let out = p.step(&sample(3.0, 0.1)).unwrap();
        assert_relative_eq!(out.budget[0], -0.2, epsilon = 1e-15);
        assert_relative_eq!(out.f_pc[0], -2.0, epsilon = 1e-12);
        // Without the bound (E(0) = 1 J, eq. 20) the same periods leave 0.2 J to spend.
        for f in [2.0, 3.0, 3.0] {
            let out = q.step(&sample(f, 0.0)).unwrap();
            assert!(!out.active[0]);
        }
        assert_relative_eq!(q.energy()[0] + 1.0, 0.2, epsilon = 1e-15);
        p.reset();
        let out = p.step(&sample(0.0, 0.7)).unwrap();
        assert_relative_eq!(out.budget[0], 0.7);
    }

    #[test]
    fn damper_port_never_triggers_pc() {
        let mut p = PortPassivity::new(&cfg(), 1e-3).unwrap();
        let mut prev = Vector6::zeros();
        for k in 0..5000 {
            let v = Vector6::from_fn(|i, _| ((k + 13 * i) as f64 * 0.31).sin());
            let out = step3(&mut p, &(-v * 40.0), &v, &Vector6::zeros()).unwrap();
            assert!(out.e_obs.iter().zip(prev.iter()).all(|(e, q)| e >= q));
            assert!(!out.active.iter().any(|a| *a));
            prev = out.e_obs;
        }
    }

    #[test]
    fn non_finite_inputs_leave_state_unchanged() {
        let mut p = PortPassivity::new(&cfg(), 0.1).unwrap();
        step3(&mut p, &x_only(2.0), &x_only(1.0), &Vector6::zeros()).unwrap();
        let before = p;
        let mut bad = Vector6::zeros();
        bad[2] = f64::NAN;
        assert!(matches!(
            step3(&mut p, &bad, &x_only(1.0), &Vector6::zeros()),
            Err(PassivityError::NonFiniteInput {
                input: "f_b",
                dof: 2,
                ..
            })
        ));
        bad[2] = f64::INFINITY;
        assert!(matches!(
            step3(&mut p, &Vector6::zeros(), &bad, &Vector6::zeros()),
            Err(PassivityError::NonFiniteInput {
                input: "xdot_b",
                dof: 2,
                ..
            })
        ));
        // Overflow on dof 5 only: no dof is updated.
        let mut huge = Vector6::repeat(1.0);
        huge[5] = f64::MAX;
        assert!(matches!(
            step3(&mut p, &huge, &(-huge), &Vector6::zeros()),
            Err(PassivityError::EnergyOverflow { dof: 5, .. })
        ));
        assert_eq!(p, before);
    }

    /// A 1 kg body on x, T = 0.1: eq. (20) asks β = 2 for a deficit of 0.2 J at 1 m/s; the limit
    /// c 2 M / T = 0.5 * 20 = 10 does not bind. A 20x deficit asks β = 40: limited to 10, and
    /// the rest (what the PC could not dissipate) stays in the observer's account.
    #[test]
    fn damping_limit_carries_the_rest_of_the_deficit_over() {
        let limited = PassivityConfig {
            beta_limit: 0.5,
            ..cfg()
        };
        let a = Matrix6::identity(); // 1 kg (1 kg m²) on every dof, uncoupled
        let sample = |f: f64, v: f64, prev: &Vector6<f64>| PortSample {
            f_b: x_only(f),
            xdot_b: x_only(v),
            f_pc_applied_prev: *prev,
            mobility: Some(a),
            ..PortSample::default()
        };
        let mut p = PortPassivity::new(&limited, 0.1).unwrap();
        let out = p.step(&sample(2.0, 1.0, &Vector6::zeros())).unwrap();
        assert_relative_eq!(out.beta[0], 2.0, epsilon = 1e-12);
        assert!(!out.saturated[0]);
        assert_relative_eq!(out.beta_max[0], 10.0, epsilon = 1e-12);
        let mut p = PortPassivity::new(&limited, 0.1).unwrap();
        let out = p.step(&sample(40.0, 1.0, &Vector6::zeros())).unwrap();
        assert_relative_eq!(out.e_obs[0], -4.0, epsilon = 1e-12);
        assert_relative_eq!(out.beta[0], 10.0, epsilon = 1e-12);
        assert!(out.saturated[0]);
        // The PC dissipated 10 N at 1 m/s over 0.1 s = 1 J of the 4 J deficit.
        let out = p.step(&sample(0.0, 1.0, &out.f_pc)).unwrap();
        assert_relative_eq!(out.e_obs[0], -3.0, epsilon = 1e-12);
        assert!(out.saturated[0] && out.active[0]);
        // Without the mobility the limited port refuses to guess, and changes nothing.
        let mut p = PortPassivity::new(&limited, 0.1).unwrap();
        let e = step3(&mut p, &x_only(2.0), &x_only(1.0), &Vector6::zeros()).unwrap_err();
        assert!(matches!(e, PassivityError::NoMobility { .. }));
        assert_eq!(p.energy(), Vector6::zeros());
    }

    /// Two coupled dofs asked beyond their own limits at once are scaled together, to the edge
    /// `T λ_max(A B) = 2c` (no mode reversed at c = 0.5).
    #[test]
    fn coupled_dofs_are_scaled_jointly() {
        let limited = PassivityConfig {
            beta_limit: 0.5,
            ..cfg()
        };
        let mut h = Matrix6::identity();
        h[(0, 3)] = 0.5;
        h[(3, 0)] = 0.5;
        let a = h.try_inverse().unwrap();
        let mut p = PortPassivity::new(&limited, 0.1).unwrap();
        let f = Vector6::new(400.0, 0.0, 0.0, 400.0, 0.0, 0.0);
        let v = Vector6::new(1.0, 0.0, 0.0, 1.0, 0.0, 0.0);
        let out = p
            .step(&PortSample {
                f_b: f,
                xdot_b: v,
                mobility: Some(a),
                ..PortSample::default()
            })
            .unwrap();
        assert!(out.saturated[0] && out.saturated[3]);
        assert!(out.beta[0] < out.beta_max[0] && out.beta[3] < out.beta_max[3]);
        let b = Matrix6::from_diagonal(&out.beta);
        let step = Matrix6::identity() - a * b * 0.1;
        let lowest = step
            .complex_eigenvalues()
            .iter()
            .map(|e| e.re)
            .fold(f64::MAX, f64::min);
        assert_relative_eq!(lowest, 0.0, epsilon = 1e-9);
    }

    #[test]
    fn invalid_config_or_period_rejected() {
        let mut c = cfg();
        c.v_min_linear = -1.0;
        let e = PortPassivity::new(&c, 1e-3).unwrap_err();
        assert!(e.to_string().contains("v_min_linear"));
        let e = PortPassivity::new(&cfg(), 0.0).unwrap_err();
        assert!(e.to_string().contains("t_m"));
    }
}
