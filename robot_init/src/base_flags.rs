//! The base and mount flags of `launcher init` as typed, read into a [`BaseInput`] and a
//! [`MountPose`]: which combinations make a base, and the default mount (the paper's LWR sits
//! 0.25 m along the base's x axis, pitched a quarter turn).

use crate::{BaseInput, InitError};
use model::MountPose;
use std::path::Path;

/// The flags, unparsed (`None`: not given).
#[derive(Clone, Copy, Debug, Default)]
pub struct BaseFlags<'a> {
    pub mass_kg: Option<f64>,
    /// `IXX,IYY,IZZ`.
    pub inertia: Option<&'a str>,
    /// `X,Y,Z`.
    pub com: Option<&'a str>,
    pub urdf: Option<&'a Path>,
    pub link: Option<&'a str>,
    /// `X,Y,Z` (m) and `R,P,Y` (rad).
    pub mount_xyz: Option<&'a str>,
    pub mount_rpy: Option<&'a str>,
}

/// `A,B,C` as three finite numbers, or an error naming the flag.
pub fn triple(flag: &str, v: &str) -> Result<[f64; 3], InitError> {
    let parts: Vec<Result<f64, _>> = v.split(',').map(|p| p.trim().parse::<f64>()).collect();
    match parts.as_slice() {
        [Ok(a), Ok(b), Ok(c)] if [a, b, c].iter().all(|x| x.is_finite()) => Ok([*a, *b, *c]),
        _ => Err(InitError::argument(
            format!("{flag} {v}"),
            "three finite numbers separated by commas are needed",
        )),
    }
}

impl BaseFlags<'_> {
    /// The base the flags describe; a flag that needs another, or two that exclude each
    /// other, is refused naming it.
    pub fn base(&self) -> Result<BaseInput, InitError> {
        match (self.urdf, self.mass_kg, self.inertia) {
            (None, None, None) => {
                for (flag, given) in [
                    ("--base-com", self.com.is_some()),
                    ("--base-link", self.link.is_some()),
                    ("--mount-xyz", self.mount_xyz.is_some()),
                    ("--mount-rpy", self.mount_rpy.is_some()),
                ] {
                    if given {
                        return Err(InitError::argument(
                            flag,
                            "only with a base (--base-mass and --base-inertia, or \
                             --base-urdf); without one, ROBOT's root link is the floating base",
                        ));
                    }
                }
                Ok(BaseInput::InUrdf)
            }
            (None, Some(mass_kg), Some(i)) => {
                if self.link.is_some() {
                    return Err(InitError::argument(
                        "--base-link",
                        "names a link of --base-urdf; a base given by its mass is one body",
                    ));
                }
                Ok(BaseInput::Body {
                    mass_kg,
                    inertia_kgm2: triple("--base-inertia", i)?,
                    com_m: self.com.map_or(Ok([0.0; 3]), |c| triple("--base-com", c))?,
                })
            }
            (Some(path), None, None) => {
                if self.com.is_some() {
                    return Err(InitError::argument(
                        "--base-com",
                        "only with --base-mass (a URDF base has its own)",
                    ));
                }
                Ok(BaseInput::Urdf {
                    path: path.to_path_buf(),
                    link: self.link.map(str::to_string),
                })
            }
            (Some(_), _, _) => Err(InitError::argument(
                "--base-urdf",
                "give either --base-urdf or --base-mass and --base-inertia, not both",
            )),
            (None, _, _) => Err(InitError::argument(
                "--base-mass and --base-inertia go together",
                "give both, or --base-urdf",
            )),
        }
    }

    /// Where the arm sits on the base; by default as the paper's LWR does.
    pub fn mount(&self) -> Result<MountPose, InitError> {
        Ok(MountPose {
            xyz_m: self
                .mount_xyz
                .map_or(Ok([0.25, 0.0, 0.0]), |v| triple("--mount-xyz", v))?,
            rpy_rad: self
                .mount_rpy
                .map_or(Ok([0.0, std::f64::consts::FRAC_PI_2, 0.0]), |v| {
                    triple("--mount-rpy", v)
                })?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_that_need_a_base_or_exclude_each_other_are_named() {
        let no_base = BaseFlags {
            mount_xyz: Some("0,0,1"),
            ..Default::default()
        };
        assert!(
            no_base
                .base()
                .unwrap_err()
                .to_string()
                .starts_with("--mount-xyz: only with a base")
        );
        let both = BaseFlags {
            mass_kg: Some(150.0),
            inertia: Some("38,20,23"),
            urdf: Some(Path::new("b.urdf")),
            ..Default::default()
        };
        assert!(
            both.base()
                .unwrap_err()
                .to_string()
                .starts_with("--base-urdf: give either")
        );
        let half = BaseFlags {
            mass_kg: Some(150.0),
            ..Default::default()
        };
        assert!(half.base().unwrap_err().to_string().contains("go together"));
        let body = BaseFlags {
            mass_kg: Some(150.0),
            inertia: Some("38, 20, 23"),
            ..Default::default()
        };
        assert_eq!(
            body.base().unwrap(),
            BaseInput::Body {
                mass_kg: 150.0,
                inertia_kgm2: [38.0, 20.0, 23.0],
                com_m: [0.0; 3]
            }
        );
        assert!(
            triple("--base-com", "1,2")
                .unwrap_err()
                .to_string()
                .contains("--base-com 1,2")
        );
        assert!(triple("--base-com", "1,2,inf").is_err());
        assert_eq!(body.mount().unwrap().xyz_m, [0.25, 0.0, 0.0]);
    }
}
