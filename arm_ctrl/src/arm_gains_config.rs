//! The `[arm]` table of a scenario: the stiffness `K_Pm` of eq. (8) as a diagonal, and the
//! damping either as a diagonal `kd` (the paper's form) or as a damping ratio, from which
//! `K_Dm` is computed on the end effector's operational-space inertia ([`crate::modal_damping`]).

use control_types::PdGainsConfig;
use control_types::{ParamError, ParamProblem};
use serde::{Deserialize, Serialize};

/// `kp = [6]` and exactly one of `kd = [6]` and `damping_ratio = ζ`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmGainsConfig {
    /// Stiffness diagonal `[x, y, z, rx, ry, rz]` (N/m, N m/rad), world axes.
    pub kp: [f64; 6],
    /// Damping diagonal (N s/m, N m s/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kd: Option<[f64; 6]>,
    /// Damping ratio of every end-effector task mode (`K_Dm` by double diagonalisation on `Λ`
    /// at the initial configuration, held constant for the run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
}

/// How the damping is given, once validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmDamping {
    /// Diagonal `K_Dm` as written.
    Diagonal([f64; 6]),
    /// `K_Dm` from `Λ` with this damping ratio.
    Ratio(f64),
}

impl ArmGainsConfig {
    /// Checks the entries and the choice; errors name the key (`kd[2]`, `damping_ratio`).
    pub fn damping(&self) -> Result<ArmDamping, ParamError> {
        match (self.kd, self.damping_ratio) {
            (Some(kd), None) => {
                PdGainsConfig { kp: self.kp, kd }.validate()?;
                Ok(ArmDamping::Diagonal(kd))
            }
            (None, Some(z)) => {
                PdGainsConfig {
                    kp: self.kp,
                    kd: [0.0; 6],
                }
                .validate()?;
                if !(z.is_finite() && z > 0.0) {
                    return Err(ParamError::new(
                        "damping_ratio",
                        ParamProblem::Choice {
                            what: format!("must be a positive finite number, got {z}"),
                        },
                    ));
                }
                Ok(ArmDamping::Ratio(z))
            }
            (Some(_), Some(_)) => Err(ParamError::new(
                "damping_ratio",
                ParamProblem::Choice {
                    what: "give either `kd` or `damping_ratio`, not both".into(),
                },
            )),
            (None, None) => Err(ParamError::new(
                "kd",
                ParamProblem::Choice {
                    what: "missing: give `kd` (a diagonal) or `damping_ratio`".into(),
                },
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(kd: Option<[f64; 6]>, z: Option<f64>) -> ArmGainsConfig {
        ArmGainsConfig {
            kp: [1.0; 6],
            kd,
            damping_ratio: z,
        }
    }

    #[test]
    fn exactly_one_damping_is_accepted_and_errors_name_the_key() {
        assert_eq!(
            cfg(Some([2.0; 6]), None).damping(),
            Ok(ArmDamping::Diagonal([2.0; 6]))
        );
        assert_eq!(cfg(None, Some(1.0)).damping(), Ok(ArmDamping::Ratio(1.0)));
        for (c, key) in [
            (cfg(Some([1.0; 6]), Some(1.0)), "`damping_ratio`"),
            (cfg(None, None), "`kd`"),
            (cfg(None, Some(-1.0)), "`damping_ratio`"),
            (cfg(None, Some(f64::NAN)), "`damping_ratio`"),
            (cfg(Some([1.0, 1.0, -1.0, 1.0, 1.0, 1.0]), None), "`kd[2]`"),
        ] {
            let e = c.damping().unwrap_err().to_string();
            assert!(e.starts_with(key), "{e}");
        }
    }
}
