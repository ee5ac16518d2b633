//! PD gains `K_P`, `K_D` (eqs. 8-9): validated 6×6 matrices, and the diagonal form that a
//! scenario file holds.

use crate::param_error::{ParamError, ParamProblem};
use nalgebra::{Matrix6, Vector6};
use serde::{Deserialize, Serialize};

/// Diagonal PD gains as written in a scenario file: `kp = [6 numbers]`, `kd = [6 numbers]`.
///
/// Order is `[x, y, z, rx, ry, rz]` (world axes): entries 0-2 are translational
/// (`kp` N/m, `kd` N s/m), entries 3-5 rotational (`kp` N m/rad, `kd` N m s/rad).
/// Entries must be finite and ≥ 0 (zero disables an axis; the paper assumes > 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdGainsConfig {
    /// Stiffness diagonal.
    pub kp: [f64; 6],
    /// Damping diagonal.
    pub kd: [f64; 6],
}

impl PdGainsConfig {
    /// Checks every entry; the error names it, e.g. `kd[4]`.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_diagonal("kp", &self.kp)?;
        check_diagonal("kd", &self.kd)
    }

    /// Validates and converts to diagonal matrices.
    pub fn to_gains(&self) -> Result<PdGains, ParamError> {
        PdGains::from_diagonal(&self.kp, &self.kd)
    }
}

impl TryFrom<PdGainsConfig> for PdGains {
    type Error = ParamError;
    fn try_from(c: PdGainsConfig) -> Result<Self, ParamError> {
        c.to_gains()
    }
}

/// Validated gain pair (`K_P`, `K_D`): finite, symmetric, positive semi-definite.
/// Fields are private so an unvalidated matrix cannot reach the control loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGains {
    kp: Matrix6<f64>,
    kd: Matrix6<f64>,
}

impl PdGains {
    /// Full matrices. Checks finiteness (error field `kp[(i, j)]`), symmetry (relative
    /// tolerance 1e-9) and positive semi-definiteness (smallest eigenvalue ≥ −1e-12 · scale).
    pub fn new(kp: Matrix6<f64>, kd: Matrix6<f64>) -> Result<Self, ParamError> {
        check_matrix("kp", &kp)?;
        check_matrix("kd", &kd)?;
        Ok(Self { kp, kd })
    }

    /// Diagonal matrices from `[x, y, z, rx, ry, rz]` lists (see [`PdGainsConfig`]).
    pub fn from_diagonal(kp: &[f64; 6], kd: &[f64; 6]) -> Result<Self, ParamError> {
        check_diagonal("kp", kp)?;
        check_diagonal("kd", kd)?;
        Ok(Self {
            kp: Matrix6::from_diagonal(&Vector6::from(*kp)),
            kd: Matrix6::from_diagonal(&Vector6::from(*kd)),
        })
    }

    /// Stiffness `K_P`.
    pub fn kp(&self) -> &Matrix6<f64> {
        &self.kp
    }

    /// Damping `K_D`.
    pub fn kd(&self) -> &Matrix6<f64> {
        &self.kd
    }
}

fn check_diagonal(name: &str, d: &[f64; 6]) -> Result<(), ParamError> {
    for (i, &v) in d.iter().enumerate() {
        if !v.is_finite() {
            return Err(ParamError::new(
                format!("{name}[{i}]"),
                ParamProblem::NonFinite { value: v },
            ));
        }
        if v < 0.0 {
            return Err(ParamError::new(
                format!("{name}[{i}]"),
                ParamProblem::Negative { value: v },
            ));
        }
    }
    Ok(())
}

fn check_matrix(name: &str, m: &Matrix6<f64>) -> Result<(), ParamError> {
    for j in 0..6 {
        for i in 0..6 {
            let v = m[(i, j)];
            if !v.is_finite() {
                return Err(ParamError::new(
                    format!("{name}[({i}, {j})]"),
                    ParamProblem::NonFinite { value: v },
                ));
            }
        }
    }
    let scale = m.amax().max(f64::MIN_POSITIVE);
    let asym = (m - m.transpose()).amax();
    if asym > 1e-9 * scale {
        return Err(ParamError::new(
            name,
            ParamProblem::NotSymmetric { value: asym },
        ));
    }
    let sym = (m + m.transpose()) * 0.5;
    let min_eig = sym.symmetric_eigenvalues().min();
    if min_eig < -1e-12 * scale {
        return Err(ParamError::new(
            name,
            ParamProblem::NotPositiveSemiDefinite { value: min_eig },
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::de::IntoDeserializer;
    use serde::de::value::Error as DeError;
    use std::collections::BTreeMap;

    const KP: [f64; 6] = [100.0, 100.0, 100.0, 10.0, 10.0, 10.0];
    const KD: [f64; 6] = [20.0, 20.0, 20.0, 2.0, 2.0, 2.0];

    #[test]
    fn diagonal_config_converts() {
        let g = PdGainsConfig { kp: KP, kd: KD }.to_gains().unwrap();
        assert_eq!(g.kp()[(3, 3)], 10.0);
        assert_eq!(g.kd()[(0, 0)], 20.0);
        assert_eq!(g.kp()[(0, 1)], 0.0);
    }

    #[test]
    fn errors_name_field_and_index() {
        let mut kd = KD;
        kd[4] = -1.0;
        let e = PdGainsConfig { kp: KP, kd }.validate().unwrap_err();
        assert_eq!(
            e,
            ParamError::new("kd[4]", ParamProblem::Negative { value: -1.0 })
        );
        assert!(e.to_string().contains("kd[4]"));
        let mut kp = KP;
        kp[0] = f64::NAN;
        let e = PdGainsConfig { kp, kd: KD }.validate().unwrap_err();
        assert!(e.field == "kp[0]" && matches!(e.problem, ParamProblem::NonFinite { .. }));
        kp[0] = f64::INFINITY;
        assert!(PdGainsConfig { kp, kd: KD }.validate().is_err());
    }

    #[test]
    fn full_matrix_checks() {
        let mut kp = Matrix6::from_diagonal(&Vector6::from(KP));
        kp[(0, 1)] = 5.0;
        kp[(1, 0)] = 5.0;
        assert!(PdGains::new(kp, Matrix6::identity()).is_ok());
        kp[(1, 0)] = 4.0;
        let e = PdGains::new(kp, Matrix6::identity()).unwrap_err();
        assert!(e.field == "kp" && matches!(e.problem, ParamProblem::NotSymmetric { .. }));
        let mut kd = Matrix6::identity();
        kd[(0, 1)] = 3.0;
        kd[(1, 0)] = 3.0; // eigenvalues 1 ± 3 -> -2
        let e = PdGains::new(Matrix6::identity(), kd).unwrap_err();
        assert!(
            e.field == "kd" && matches!(e.problem, ParamProblem::NotPositiveSemiDefinite { .. })
        );
        kd[(2, 2)] = f64::NAN;
        let e = PdGains::new(Matrix6::identity(), kd).unwrap_err();
        assert!(e.field == "kd[(2, 2)]" && matches!(e.problem, ParamProblem::NonFinite { .. }));
    }

    #[test]
    fn deserializes_and_rejects_unknown_fields() {
        let mut m: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
        m.insert("kp", KP.to_vec());
        m.insert("kd", KD.to_vec());
        let d: serde::de::value::MapDeserializer<'_, _, DeError> = m.clone().into_deserializer();
        let c = PdGainsConfig::deserialize(d).unwrap();
        assert_eq!(c, PdGainsConfig { kp: KP, kd: KD });
        m.insert("ki", KD.to_vec());
        let r: Result<PdGainsConfig, DeError> = PdGainsConfig::deserialize(m.into_deserializer());
        assert!(r.is_err());
    }
}
