//! PO + PC on the 6-dof base port `(F_b, ẋ_b)`, each dof separately (eq. 18), every `T_m`.

use crate::config::PassivityConfig;
use crate::error::PassivityError;
use crate::passivity_controller::PassivityController;
use crate::passivity_observer::PassivityObserver;
use crate::pc_application::PcApplication;
use nalgebra::Vector6;

/// Result of one [`PortPassivity::step`]. Dof order `[x, y, z, rx, ry, rz]`, world.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PcOutput {
    /// `E_obs(k)` per dof (J), eq. (19) with the absorbed-positive sign.
    pub e_obs: Vector6<f64>,
    /// `β(k)` per dof (eq. 20), zero when disabled.
    pub beta: Vector6<f64>,
    /// `F_pc(k) = −β ẋ` (eq. 21), `[f; n]` to add to the base wrench, zero when disabled.
    pub f_pc: Vector6<f64>,
    /// The PC requests a non-zero force on this dof.
    pub active: [bool; 6],
    /// The force cap limited this dof; the remaining deficit is carried over.
    pub saturated: [bool; 6],
}

/// Passivity observer and controller on the base-controller port.
///
/// Per fast tick `k`, with `F_b` the (held) base-controller wrench WITHOUT the PC force:
/// 1. `out = step(F_b(k), ẋ_b(k), F_pc_applied(k−1))?`
/// 2. `F_pc_applied(k)`: `out.f_pc` at the fast rate, or sampled every `n` ticks and held
/// 3. command `F_b(k) + F_pc_applied(k)` to the base (eq. 22); keep `F_pc_applied(k)`.
///
/// Non-finite inputs, or energies that would overflow, return an error and leave all six
/// dofs unchanged (no partial update); for finite inputs `f_pc` is always finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortPassivity {
    enabled: bool,
    application: PcApplication,
    observers: [PassivityObserver; 6],
    controllers: [PassivityController; 6],
}

impl PortPassivity {
    /// Validates `config` (errors name the field) and `t_m` (fast period, s).
    pub fn new(config: &PassivityConfig, t_m: f64) -> Result<Self, PassivityError> {
        config.validate()?;
        let observer = PassivityObserver::new(t_m, config.sampling)?;
        let make = |i: usize| {
            PassivityController::new(
                t_m,
                config.e0[i],
                config.deficit,
                config.v_min(i),
                config.f_max(i),
            )
        };
        let controllers = [make(0)?, make(1)?, make(2)?, make(3)?, make(4)?, make(5)?];
        Ok(Self {
            enabled: config.enabled,
            application: config.application,
            observers: [observer; 6],
            controllers,
        })
    }

    /// One fast tick: PO (eq. 19) then, if enabled, PC (eqs. 20-21).
    ///
    /// `f_b`: base-controller wrench applied to the base (world, at CoM), without PC.
    /// `xdot_b`: base twist `[v_com; ω]` (world). `f_pc_applied_prev`: PC wrench that
    /// actually acted on the base during the previous tick (zero if none / disabled).
    pub fn step(
        &mut self,
        f_b: &Vector6<f64>,
        xdot_b: &Vector6<f64>,
        f_pc_applied_prev: &Vector6<f64>,
    ) -> Result<PcOutput, PassivityError> {
        for (input, v) in [
            ("f_b", f_b),
            ("xdot_b", xdot_b),
            ("f_pc_applied_prev", f_pc_applied_prev),
        ] {
            if let Some((dof, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(PassivityError::NonFiniteInput { input, dof, value });
            }
        }
        // Update a copy so that an overflow on one dof leaves every dof untouched.
        let mut observers = self.observers;
        let mut out = PcOutput::default();
        for (i, o) in observers.iter_mut().enumerate() {
            out.e_obs[i] = o
                .update(f_b[i], xdot_b[i], f_pc_applied_prev[i])
                .map_err(|e| e.at_dof(i))?;
        }
        self.observers = observers;
        if self.enabled {
            for (i, c) in self.controllers.iter().enumerate() {
                let r = c.compute(out.e_obs[i], xdot_b[i]);
                out.beta[i] = r.beta;
                out.f_pc[i] = r.f_pc;
                out.active[i] = r.active;
                out.saturated[i] = r.saturated;
            }
        }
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

    /// Observers back to zero energy.
    pub fn reset(&mut self) {
        for o in &mut self.observers {
            o.reset();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::passivity_controller::Deficit;
    use approx::assert_relative_eq;

    fn cfg() -> PassivityConfig {
        PassivityConfig {
            application: PcApplication::FastRate,
            ..PassivityConfig::default()
        }
    }

    fn x_only(x: f64) -> Vector6<f64> {
        Vector6::new(x, 0.0, 0.0, 0.0, 0.0, 0.0)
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
            let out = p.step(&x_only(f), &x_only(v), &applied).unwrap();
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
        let out = p
            .step(&x_only(2.0), &x_only(1.0), &Vector6::zeros())
            .unwrap();
        assert_relative_eq!(out.e_obs[0], -0.2, epsilon = 1e-15);
        for v in [0.0, 5e-324, -2e-310, 0.0] {
            let out = p.step(&x_only(2.0), &x_only(v), &Vector6::zeros()).unwrap();
            assert!(out.f_pc.iter().all(|x| *x == 0.0) && out.beta.iter().all(|x| *x == 0.0));
            assert!(!out.active[0]);
            assert!(out.e_obs[0] < -0.19); // deficit still there
        }
        // Motion resumes: v = 1, F_b = 0: the whole deficit is dissipated in one sample.
        let e = p.energy()[0];
        let out = p
            .step(&Vector6::zeros(), &x_only(1.0), &Vector6::zeros())
            .unwrap();
        assert_relative_eq!(out.e_obs[0], e, epsilon = 1e-15);
        assert_relative_eq!(out.f_pc[0], e / 0.1, epsilon = 1e-12);
        let out = p.step(&Vector6::zeros(), &x_only(1.0), &out.f_pc).unwrap();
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
        let out = p
            .step(&x_only(2.0), &x_only(1.0), &Vector6::zeros())
            .unwrap();
        assert_relative_eq!(out.f_pc[0], -1.0);
        assert!(out.saturated[0]);
        let out = p.step(&Vector6::zeros(), &x_only(1.0), &out.f_pc).unwrap();
        assert_relative_eq!(out.e_obs[0], -0.1, epsilon = 1e-12); // only 0.1 J was absorbed
        assert_relative_eq!(out.f_pc[0], -1.0, epsilon = 1e-12);
        let out = p.step(&Vector6::zeros(), &x_only(1.0), &out.f_pc).unwrap();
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
        let out = p.step(&f, &v, &Vector6::zeros()).unwrap();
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
            out = p.step(&(v * 3.0), &v, &Vector6::zeros()).unwrap(); // active element
        }
        assert!(out.e_obs.iter().all(|e| *e < -1.0));
        assert_eq!(out.f_pc, Vector6::zeros());
        assert_eq!(out.beta, Vector6::zeros());
        assert!(!out.active.iter().any(|a| *a));
        p.set_enabled(true);
        let out = p
            .step(&Vector6::zeros(), &Vector6::repeat(1.0), &Vector6::zeros())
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
            let out = p
                .step(&x_only(3.0), &x_only(1.0), &Vector6::zeros())
                .unwrap();
            assert_relative_eq!(out.e_obs[0], -0.3, epsilon = 1e-12);
            let out = p.step(&Vector6::zeros(), &x_only(1.0), &out.f_pc).unwrap();
            assert_relative_eq!(out.e_obs[0], level, epsilon = 1e-12);
            assert!(out.f_pc[0].abs() < 1e-9); // at most round-off is left
        }
    }

    #[test]
    fn damper_port_never_triggers_pc() {
        let mut p = PortPassivity::new(&cfg(), 1e-3).unwrap();
        let mut prev = Vector6::zeros();
        for k in 0..5000 {
            let v = Vector6::from_fn(|i, _| ((k + 13 * i) as f64 * 0.31).sin());
            let out = p.step(&(-v * 40.0), &v, &Vector6::zeros()).unwrap();
            assert!(out.e_obs.iter().zip(prev.iter()).all(|(e, q)| e >= q));
            assert!(!out.active.iter().any(|a| *a));
            prev = out.e_obs;
        }
    }

    #[test]
    fn non_finite_inputs_leave_state_unchanged() {
        let mut p = PortPassivity::new(&cfg(), 0.1).unwrap();
        p.step(&x_only(2.0), &x_only(1.0), &Vector6::zeros())
            .unwrap();
        let before = p;
        let mut bad = Vector6::zeros();
        bad[2] = f64::NAN;
        assert!(matches!(
            p.step(&bad, &x_only(1.0), &Vector6::zeros()),
            Err(PassivityError::NonFiniteInput {
                input: "f_b",
                dof: 2,
                ..
            })
        ));
        bad[2] = f64::INFINITY;
        assert!(matches!(
            p.step(&Vector6::zeros(), &bad, &Vector6::zeros()),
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
            p.step(&huge, &(-huge), &Vector6::zeros()),
            Err(PassivityError::EnergyOverflow { dof: 5, .. })
        ));
        assert_eq!(p, before);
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
