//! `[[model.link]]`: the inertial parameters of a body of the robot, set in the scenario on top
//! of the URDF's (a dispersion campaign draws them; a user corrects a datasheet value without
//! editing the URDF).
//!
//! Each entry names a moving body of the loaded model (the base link, or the child link of a
//! revolute joint) and sets any of its mass, centre of mass and rotational inertia; what it
//! does not set stays as loaded. Values are in the link's own frame (the URDF link frame, which
//! is the body frame of `model::Body`): `com_m` from the link origin, `inertia_kgm2` about the
//! centre of mass, axes of the link frame. A body that has fixed links merged into it is set as a
//! whole (its merged mass, centre of mass and inertia), so that an entry means one rigid body.
//!
//! The result is checked as the URDF reader checks a link: mass finite and > 0, inertia positive
//! definite, principal moments within the triangle inequality unless the link is listed in
//! `accept_nonphysical_inertia`.

use crate::FieldError;
use model::Model;
use model::spatial::Inertia;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

/// Relative slack of the principal-moment checks (as the URDF reader's).
const INERTIA_TOL: f64 = 1e-9;

/// `[model]`: changes to the robot as loaded from `robot`.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModelOverrides {
    /// `[[model.link]]`, applied in order.
    #[serde(default)]
    pub link: Vec<LinkOverride>,
}

/// One `[[model.link]]` entry.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LinkOverride {
    /// The body's URDF link name (the base link or a revolute joint's child). Parsed with a
    /// default so that the key reference sees every key of an entry; an empty one is refused.
    #[serde(default)]
    pub name: String,
    /// Mass (kg), > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Centre of mass in the link frame (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com_m: Option<[f64; 3]>,
    /// Rotational inertia about the centre of mass, link axes, `[ixx, iyy, izz, ixy, ixz, iyz]`
    /// (kg m^2), the URDF's six numbers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia_kgm2: Option<[f64; 6]>,
}

impl ModelOverrides {
    pub fn is_empty(&self) -> bool {
        self.link.is_empty()
    }
}

impl LinkOverride {
    /// The body `name` of `model` as loaded, every value filled in: what an entry that sets
    /// nothing stands for (a campaign scales these).
    pub fn nominal(model: &Model, name: &str) -> Option<LinkOverride> {
        let body = model.bodies.iter().find(|b| b.name == name)?;
        let i = &body.inertia;
        let c = i.com().unwrap_or_else(Vector3::zeros);
        let ic = i.inertia_at_com();
        Some(LinkOverride {
            name: name.to_string(),
            mass_kg: Some(i.mass),
            com_m: Some([c.x, c.y, c.z]),
            inertia_kgm2: Some([
                ic[(0, 0)],
                ic[(1, 1)],
                ic[(2, 2)],
                ic[(0, 1)],
                ic[(0, 2)],
                ic[(1, 2)],
            ]),
        })
    }
}

/// Applies `overrides` to `model`; errors name `model.link[k].<key>`. `accept` is the
/// scenario's `accept_nonphysical_inertia`.
pub(crate) fn apply(
    overrides: &ModelOverrides,
    model: &mut Model,
    accept: &[String],
) -> Result<(), FieldError> {
    for (k, o) in overrides.link.iter().enumerate() {
        let key = |field: &str| format!("model.link[{k}].{field}");
        // The values as written first (their errors name their key), then the body.
        if let Some(m) = o.mass_kg
            && !(m.is_finite() && m > 0.0)
        {
            return Err(FieldError::new(
                key("mass_kg"),
                format!("must be finite and > 0, got {m}"),
            ));
        }
        if o.com_m.is_some_and(|c| c.iter().any(|x| !x.is_finite())) {
            return Err(FieldError::new(key("com_m"), "must be finite"));
        }
        if o.name.is_empty() {
            return Err(FieldError::new(key("name"), "required: the body to set"));
        }
        let Some(body) = model.bodies.iter_mut().find(|b| b.name == o.name) else {
            let reason = match model.frames.iter().find(|f| f.name == o.name) {
                Some(f) => format!(
                    "link `{}` is fixed to body `{}`; set that body (its merged inertia) instead",
                    o.name, f.parent_link
                ),
                None => format!("the robot has no link `{}`", o.name),
            };
            return Err(FieldError::new(key("name"), reason));
        };
        let old = body.inertia;
        let mass = o.mass_kg.unwrap_or(old.mass);
        if !(mass.is_finite() && mass > 0.0) {
            return Err(FieldError::new(
                key("mass_kg"),
                format!("must be finite and > 0, got {mass}"),
            ));
        }
        let com = match o.com_m {
            Some(c) => {
                if c.iter().any(|x| !x.is_finite()) {
                    return Err(FieldError::new(key("com_m"), "must be finite"));
                }
                Vector3::from(c)
            }
            None => old.com().unwrap_or_else(Vector3::zeros),
        };
        let ic = match o.inertia_kgm2 {
            Some([xx, yy, zz, xy, xz, yz]) => {
                let m = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
                check_inertia(&m, accept.iter().any(|a| a == &o.name))
                    .map_err(|r| FieldError::new(key("inertia_kgm2"), r))?;
                m
            }
            None => old.inertia_at_com(),
        };
        body.inertia = Inertia::from_com(mass, com, &ic);
    }
    Ok(())
}

/// A rigid body's rotational inertia about its centre of mass: finite, positive definite, the
/// largest principal moment at most the sum of the other two (`accept_nonphysical` waives the
/// last, as for the URDF).
pub fn check_inertia(ic: &Matrix3<f64>, accept_nonphysical: bool) -> Result<(), String> {
    if ic.iter().any(|x| !x.is_finite()) {
        return Err("has a non-finite entry".into());
    }
    let eig = SymmetricEigen::new(*ic).eigenvalues;
    let mut m = [eig[0], eig[1], eig[2]];
    m.sort_by(f64::total_cmp);
    let scale = ic.abs().max();
    if m[0] <= INERTIA_TOL * scale {
        return Err(format!(
            "not positive definite (principal moments {m:?} kg m^2)"
        ));
    }
    if !accept_nonphysical && m[2] > (m[0] + m[1]) * (1.0 + INERTIA_TOL) {
        return Err(format!(
            "violates the triangle inequality: principal moment {} > {} + {} kg m^2 (no rigid body has it)",
            m[2], m[0], m[1]
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Setup;
    use std::path::PathBuf;

    fn paper() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity.toml")
    }

    fn with(link: LinkOverride) -> Result<Setup, crate::ScenarioError> {
        let s = Setup::load(paper()).unwrap();
        let mut f = s.file().clone();
        f.model.link.push(link);
        Setup::new(f, &paper())
    }

    #[test]
    fn nominal_entry_leaves_the_model_as_loaded() {
        let s = Setup::load(paper()).unwrap();
        let base = &s.model().bodies[0];
        let n = LinkOverride::nominal(s.model(), &base.name).unwrap();
        let t = with(n).unwrap();
        let (a, b) = (&s.model().bodies[0].inertia, &t.model().bodies[0].inertia);
        assert_eq!(a.mass, b.mass);
        assert!((a.h - b.h).norm() <= 1e-12 && (a.io - b.io).norm() <= 1e-12);
    }

    #[test]
    fn mass_is_set_and_the_rest_kept() {
        let s = Setup::load(paper()).unwrap();
        let name = s.model().bodies[0].name.clone();
        let t = with(LinkOverride {
            name,
            mass_kg: Some(160.0),
            ..Default::default()
        })
        .unwrap();
        assert_eq!(t.model().bodies[0].inertia.mass, 160.0);
        let (a, b) = (
            s.model().bodies[0].inertia.inertia_at_com(),
            t.model().bodies[0].inertia.inertia_at_com(),
        );
        assert!((a - b).norm() <= 1e-9, "{a} {b}");
    }

    #[test]
    fn bad_entries_name_the_key_and_why() {
        let s = Setup::load(paper()).unwrap();
        let base = s.model().bodies[0].name.clone();
        let e = |l: LinkOverride| with(l).expect_err("refused").to_string();
        let m = e(LinkOverride {
            name: "no_such".into(),
            ..Default::default()
        });
        assert!(
            m.contains("`model.link[0].name`: the robot has no link `no_such`"),
            "{m}"
        );
        let m = e(LinkOverride {
            name: base.clone(),
            mass_kg: Some(-1.0),
            ..Default::default()
        });
        assert!(
            m.contains("`model.link[0].mass_kg`: must be finite and > 0"),
            "{m}"
        );
        let m = e(LinkOverride {
            name: base,
            inertia_kgm2: Some([10.0, 1.0, 1.0, 0.0, 0.0, 0.0]),
            ..Default::default()
        });
        assert!(
            m.contains("`model.link[0].inertia_kgm2`: violates the triangle"),
            "{m}"
        );
        assert!(m.contains("paper_passivity.toml"), "{m}");
    }
}
