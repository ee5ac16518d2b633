//! `[mount]`: the robot composed of a base and an arm instead of one URDF with a floating
//! root. With this table, `robot` is the arm's URDF (its root link fixed to the base) and the
//! base is either one rigid body (`base_mass_kg`, `base_inertia_kgm2`, `base_com_m`) or a URDF
//! of its own (`base_urdf`, its root link floating, the arm on `base_link`). Paths are
//! relative to the scenario file, as `robot` is.

use crate::FieldError;
use model::{BaseSpec, MountPose};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `[mount]` table.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Mount {
    /// Base mass (kg), with `base_inertia_kgm2`; or leave both out and name `base_urdf`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_mass_kg: Option<f64>,
    /// Base inertia about its centre of mass in the base frame (kg m^2), URDF order
    /// `[ixx, ixy, ixz, iyy, iyz, izz]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_inertia_kgm2: Option<[f64; 6]>,
    /// Base centre of mass in the base frame (m); default the frame's origin.
    #[serde(default)]
    pub base_com_m: [f64; 3],
    /// A URDF of the base (root link floating), in place of the mass and inertia.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_urdf: Option<PathBuf>,
    /// The link of `base_urdf` the arm is mounted on (default its root link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_link: Option<String>,
    /// The arm's root link in the base frame (m), and its roll, pitch, yaw about fixed x, y, z
    /// (rad): a URDF `<origin>` of the fixed joint `mount`.
    #[serde(default)]
    pub xyz_m: [f64; 3],
    #[serde(default)]
    pub rpy_rad: [f64; 3],
}

impl Mount {
    /// The base and the mount pose this table describes; `dir` is the scenario's folder.
    pub(crate) fn spec(&self, dir: &Path) -> Result<(BaseSpec, MountPose), FieldError> {
        let finite = |key: &str, v: &[f64]| match v.iter().position(|x| !x.is_finite()) {
            Some(i) => Err(FieldError::new(
                format!("mount.{key}[{i}]"),
                format!("must be finite, got {}", v[i]),
            )),
            None => Ok(()),
        };
        finite("xyz_m", &self.xyz_m)?;
        finite("rpy_rad", &self.rpy_rad)?;
        finite("base_com_m", &self.base_com_m)?;
        let pose = MountPose {
            xyz_m: self.xyz_m,
            rpy_rad: self.rpy_rad,
        };
        let base = match (&self.base_urdf, self.base_mass_kg, self.base_inertia_kgm2) {
            (Some(urdf), None, None) => BaseSpec::Urdf {
                path: dir.join(urdf),
                link: self.base_link.clone(),
            },
            (None, Some(mass_kg), Some(inertia_kgm2)) => {
                if !(mass_kg.is_finite() && mass_kg > 0.0) {
                    return Err(FieldError::new(
                        "mount.base_mass_kg",
                        format!("must be positive and finite, got {mass_kg}"),
                    ));
                }
                finite("base_inertia_kgm2", &inertia_kgm2)?;
                if self.base_link.is_some() {
                    return Err(FieldError::new(
                        "mount.base_link",
                        "names a link of `base_urdf`; a base given by its mass has one link",
                    ));
                }
                BaseSpec::Body {
                    mass_kg,
                    inertia_kgm2,
                    com_m: self.base_com_m,
                }
            }
            (Some(_), _, _) => {
                return Err(FieldError::new(
                    "mount.base_urdf",
                    "give either `base_urdf` or `base_mass_kg` and `base_inertia_kgm2`, not both",
                ));
            }
            (None, _, _) => {
                return Err(FieldError::new(
                    "mount.base_mass_kg",
                    "the base needs `base_mass_kg` and `base_inertia_kgm2` together (or `base_urdf`)",
                ));
            }
        };
        Ok((base, pose))
    }
}
