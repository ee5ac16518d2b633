//! Scenario-file configuration of the PO/PC pair.

use crate::energy_budget::Budget;
use crate::error::{
    ConfigProblem, PassivityError, require_cap, require_non_negative_finite, require_positive,
};
use crate::passivity_controller::Deficit;
use crate::passivity_observer::EnergySampling;
use crate::pc_application::PcApplication;
use serde::{Deserialize, Serialize};

/// Configuration of [`crate::PortPassivity`]. Every field has a default (shown), so a
/// scenario may give only what it changes. Dof order `[x, y, z, rx, ry, rz]` (world axes).
///
/// ```toml
/// enabled = true            # false: observer only (paper Fig. 7), f_pc = 0
/// e0 = [0, 0, 0, 0, 0, 0]   # E(0) per dof, J (see spring_energy_per_dof)
/// deficit = "paper"         # or "threshold"
/// v_min_linear = 1e-3       # m/s, PC dead zone on translation dofs
/// v_min_angular = 1e-3      # rad/s, PC dead zone on rotation dofs
/// f_max_linear = inf        # N, PC force cap per translation dof (inf = none)
/// f_max_angular = inf       # N m, PC torque cap per rotation dof
/// application = "fast_rate" # or "slow_rate", eq. (22)
/// sampling = "paper"        # or "exact": observer correlation (EnergySampling)
/// budget = "none"           # or "spring": E(0) and its bound from the base spring (Budget)
/// beta_limit = 0.5          # β ≤ 0.5 · 2 M / T_m (damping_limit), inf = eq. (20) as printed
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PassivityConfig {
    /// PC on. When off the observer still runs; `f_pc`, `β` are zero.
    pub enabled: bool,
    /// Initial energy storage `E(0)` per dof (J), ≥ 0: the PC acts when `E_obs < −E0`
    /// (eq. 20). Per dof because the base spring's initial charge differs per axis.
    pub e0: [f64; 6],
    /// What deficit the PC dissipates (eq. 20 as printed, or Hannaford-Ryu threshold).
    pub deficit: Deficit,
    /// Dead zone on translation speed (m/s), > 0: below it the PC waits, deficit carried over.
    /// Default 1e-3: with `T_m` = 1 ms a deficit of 1 mJ then needs at most 1 kN.
    pub v_min_linear: f64,
    /// Dead zone on rotation speed (rad/s), > 0. Default 1e-3.
    pub v_min_angular: f64,
    /// Cap on each translation PC force (N), ≥ 0, `inf` = no cap. Default `inf`.
    pub f_max_linear: f64,
    /// Cap on each rotation PC torque (N m), ≥ 0, `inf` = no cap. Default `inf`.
    pub f_max_angular: f64,
    /// Where `F_pc` reaches the base (eq. 22). Default `fast_rate`: the one that reproduces
    /// Fig. 10 (README, "Eq. (22)").
    pub application: PcApplication,
    /// Observer correlation. Default `paper` (eq. 19).
    pub sampling: EnergySampling,
    /// What the PC compares `E_obs` with. Default `none` (eq. 20 with `e0`); `spring` needs
    /// `e0` all zero (it sets `E(0)` itself) and `deficit = "threshold"`.
    pub budget: Budget,
    /// The sampled damper's limit (`crate::damping_limit`): the fraction `c` of the stability
    /// edge `2 M_i / T_m` that `β` may reach, per dof and jointly over the coupled dofs;
    /// `0 < c < 1`, or `inf` for eq. (20) as printed (no limit). Default 0.5: the PC at most
    /// stops the base's motion in one period, never reverses it.
    pub beta_limit: f64,
}

impl Default for PassivityConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            e0: [0.0; 6],
            deficit: Deficit::Paper,
            v_min_linear: 1e-3,
            v_min_angular: 1e-3,
            f_max_linear: f64::INFINITY,
            f_max_angular: f64::INFINITY,
            application: PcApplication::FastRate,
            sampling: EnergySampling::Paper,
            budget: Budget::None,
            beta_limit: 0.5,
        }
    }
}

impl PassivityConfig {
    /// Checks all fields; the error names the first bad one (e.g. `e0[4]`, `v_min_angular`).
    pub fn validate(&self) -> Result<(), PassivityError> {
        for (i, &e) in self.e0.iter().enumerate() {
            require_non_negative_finite(&format!("e0[{i}]"), e)?;
        }
        require_positive("v_min_linear", self.v_min_linear)?;
        require_positive("v_min_angular", self.v_min_angular)?;
        require_cap("f_max_linear", self.f_max_linear)?;
        require_cap("f_max_angular", self.f_max_angular)?;
        if !(self.beta_limit == f64::INFINITY || (self.beta_limit > 0.0 && self.beta_limit < 1.0)) {
            return Err(PassivityError::config(
                "beta_limit",
                ConfigProblem::Conflict {
                    message: format!(
                        "must be a fraction of the stability edge 2 M / T_m above 0 and below 1, \
                         or inf for no limit (eq. 20 as printed), got {}",
                        self.beta_limit
                    ),
                },
            ));
        }
        if self.budget == Budget::Spring {
            if let Some(i) = self.e0.iter().position(|&e| e != 0.0) {
                return Err(PassivityError::config(
                    format!("e0[{i}]"),
                    ConfigProblem::Conflict {
                        message: "must be 0 with budget = \"spring\", which takes E(0) from \
                                  the base controller's spring"
                            .into(),
                    },
                ));
            }
            if self.deficit != Deficit::Threshold {
                return Err(PassivityError::config(
                    "deficit",
                    ConfigProblem::Conflict {
                        message: "must be \"threshold\" with budget = \"spring\" (the PC \
                                  brings the budget back to zero)"
                            .into(),
                    },
                ));
            }
        }
        Ok(())
    }

    /// Dead zone of dof `i` (0-2 linear, 3-5 angular).
    pub fn v_min(&self, dof: usize) -> f64 {
        if dof < 3 {
            self.v_min_linear
        } else {
            self.v_min_angular
        }
    }

    /// The damping limit's fraction, `None` for no limit (`inf`).
    pub fn limit_fraction(&self) -> Option<f64> {
        self.beta_limit.is_finite().then_some(self.beta_limit)
    }

    /// Force cap of dof `i` (0-2 linear, 3-5 angular).
    pub fn f_max(&self, dof: usize) -> f64 {
        if dof < 3 {
            self.f_max_linear
        } else {
            self.f_max_angular
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::de::IntoDeserializer;
    use serde::de::value::{Error as DeError, MapDeserializer, StrDeserializer};
    use std::collections::BTreeMap;

    #[test]
    fn defaults_validate() {
        let c = PassivityConfig::default();
        c.validate().unwrap();
        assert!(c.enabled && c.deficit == Deficit::Paper);
        assert_eq!(c.application, PcApplication::FastRate);
        assert_eq!(c.sampling, EnergySampling::Paper);
        assert_eq!(c.budget, Budget::None);
        assert_eq!((c.v_min(2), c.f_max(5)), (1e-3, f64::INFINITY));
    }

    #[test]
    fn validation_names_field() {
        let bad = |c: PassivityConfig| c.validate().unwrap_err().to_string();
        let d = PassivityConfig::default();
        let e0 = [0.0, 0.0, 0.0, 0.0, -1.0, 0.0];
        assert!(bad(PassivityConfig { e0, ..d }).contains("e0[4]"));
        let e0 = [f64::INFINITY, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert!(bad(PassivityConfig { e0, ..d }).contains("e0[0]"));
        let v_min_angular = 0.0;
        assert!(bad(PassivityConfig { v_min_angular, ..d }).contains("v_min_angular"));
        for f_max_linear in [-1.0, f64::NAN] {
            assert!(bad(PassivityConfig { f_max_linear, ..d }).contains("f_max_linear"));
        }
        let spring = PassivityConfig {
            budget: Budget::Spring,
            deficit: Deficit::Threshold,
            ..d
        };
        spring.validate().unwrap();
        let e0 = [0.0, 0.0, 0.5, 0.0, 0.0, 0.0];
        assert!(bad(PassivityConfig { e0, ..spring }).contains("`e0[2]`"));
        let deficit = Deficit::Paper;
        assert!(bad(PassivityConfig { deficit, ..spring }).contains("`deficit` must be"));
        for beta_limit in [0.0, -0.5, 1.0, 2.0, f64::NAN, f64::NEG_INFINITY] {
            let e = bad(PassivityConfig { beta_limit, ..d });
            assert!(e.starts_with("`beta_limit` must be a fraction"), "{e}");
        }
        for beta_limit in [1e-3, 0.5, 0.999, f64::INFINITY] {
            PassivityConfig { beta_limit, ..d }.validate().unwrap();
        }
        assert_eq!(PassivityConfig::default().limit_fraction(), Some(0.5));
        let none = PassivityConfig {
            beta_limit: f64::INFINITY,
            ..d
        };
        assert_eq!(none.limit_fraction(), None);
    }

    #[test]
    fn partial_map_uses_defaults_and_unknown_field_is_rejected() {
        let mut m: BTreeMap<&str, f64> = BTreeMap::new();
        m.insert("v_min_linear", 0.01);
        let d: MapDeserializer<'_, _, DeError> = m.clone().into_deserializer();
        let c = PassivityConfig::deserialize(d).unwrap();
        assert_eq!(c.v_min_linear, 0.01);
        assert_eq!(c.v_min_angular, 1e-3);
        m.insert("v_min", 0.01);
        let d: MapDeserializer<'_, _, DeError> = m.into_deserializer();
        assert!(PassivityConfig::deserialize(d).is_err());
        let d: StrDeserializer<'_, DeError> = "threshold".into_deserializer();
        assert_eq!(Deficit::deserialize(d).unwrap(), Deficit::Threshold);
        let d: StrDeserializer<'_, DeError> = "paper".into_deserializer();
        assert_eq!(Deficit::deserialize(d).unwrap(), Deficit::Paper);
        let d: StrDeserializer<'_, DeError> = "exact".into_deserializer();
        assert_eq!(
            EnergySampling::deserialize(d).unwrap(),
            EnergySampling::Exact
        );
        let d: StrDeserializer<'_, DeError> = "spring".into_deserializer();
        assert_eq!(Budget::deserialize(d).unwrap(), Budget::Spring);
        let d: StrDeserializer<'_, DeError> = "interval".into_deserializer();
        assert!(EnergySampling::deserialize(d).is_err());
    }
}
