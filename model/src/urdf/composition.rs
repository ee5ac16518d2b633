//! A robot composed of a base and an arm: the arm's URDF (its root fixed to the base at a
//! mount pose) on a base given by its rigid-body data or by a URDF of its own. The composed
//! tree is built exactly as one URDF with the base as its floating root would be (fixed joints
//! merged, base frame moved to the centre of mass), so a composition written out as one file
//! gives the same model.

use super::document::{InertiaMatrix, Inertial, Joint, JointType, Limit, Link, Pose, Robot};
use super::tree::Tree;
use super::{ModelOptions, build};
use crate::{Model, ModelError};
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Name of the fixed joint that mounts the arm's root link on the base.
pub const MOUNT_JOINT: &str = "mount";
/// Name of the base link of a base given by its rigid-body data.
pub const BASE_LINK: &str = "composed_base";

/// The floating base of a composition.
#[derive(Clone, Debug)]
pub enum BaseSpec {
    /// One rigid body: mass (kg), inertia about its centre of mass in the base frame (kg m^2,
    /// URDF order `ixx ixy ixz iyy iyz izz`), centre of mass in the base frame (m). Its frame,
    /// the one the mount pose is given in, is link [`BASE_LINK`].
    Body {
        mass_kg: f64,
        inertia_kgm2: [f64; 6],
        com_m: [f64; 3],
    },
    /// The URDF at `path` (its root link is the floating base); the arm is mounted on `link`
    /// (default: the root link).
    Urdf { path: PathBuf, link: Option<String> },
}

/// Where the arm's root link sits in the base link's frame: translation (m) and roll, pitch,
/// yaw about fixed x, y, z (rad), as a URDF `<origin>`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MountPose {
    pub xyz_m: [f64; 3],
    pub rpy_rad: [f64; 3],
}

impl Model {
    /// The model of the arm URDF at `arm` mounted on `base` at `mount`. The arm's root link
    /// (no joint's child) is joined to the base by a fixed joint [`MOUNT_JOINT`]; link names
    /// of the base and the arm must differ. Errors name the file they come from.
    pub fn from_composition(
        base: &BaseSpec,
        arm: &Path,
        mount: &MountPose,
        options: &ModelOptions,
    ) -> Result<Model, ModelError> {
        let arm_robot = read(arm)?;
        let arm_root = {
            let tree = Tree::of(&arm_robot, arm)?;
            arm_robot.links[tree.root].name.clone()
        };
        let (mut robot, mount_link, base_path): (Robot, String, String) = match base {
            BaseSpec::Body {
                mass_kg,
                inertia_kgm2: [ixx, ixy, ixz, iyy, iyz, izz],
                com_m,
            } => {
                let link = Link {
                    name: BASE_LINK.to_string(),
                    inertial: Inertial {
                        origin: Pose {
                            xyz: *com_m,
                            rpy: [0.0; 3],
                        },
                        mass: *mass_kg,
                        inertia: InertiaMatrix {
                            ixx: *ixx,
                            ixy: *ixy,
                            ixz: *ixz,
                            iyy: *iyy,
                            iyz: *iyz,
                            izz: *izz,
                        },
                    },
                };
                let robot = Robot {
                    name: String::new(),
                    links: vec![link],
                    joints: Vec::new(),
                };
                (
                    robot,
                    BASE_LINK.to_string(),
                    format!("the composed base link `{BASE_LINK}`"),
                )
            }
            BaseSpec::Urdf { path, link } => {
                let robot = read(path)?;
                let root = {
                    let tree = Tree::of(&robot, path)?;
                    robot.links[tree.root].name.clone()
                };
                let mount_link = link.clone().unwrap_or(root);
                if !robot.links.iter().any(|l| l.name == mount_link) {
                    return Err(bad(
                        path,
                        &mount_link,
                        "the mount link is not a link of the base URDF",
                    ));
                }
                (
                    robot,
                    mount_link,
                    format!("the base URDF {}", path.display()),
                )
            }
        };
        let names: HashSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        if let Some(clash) = arm_robot
            .links
            .iter()
            .find(|l| names.contains(l.name.as_str()))
        {
            return Err(bad(
                arm,
                &clash.name,
                format!("link name used by {base_path} as well"),
            ));
        }
        if let Some(clash) = arm_robot
            .joints
            .iter()
            .find(|j| j.name == MOUNT_JOINT || robot.joints.iter().any(|b| b.name == j.name))
        {
            return Err(bad(
                arm,
                &clash.name,
                "joint name used by the base or the mount as well",
            ));
        }
        robot.joints.push(Joint {
            name: MOUNT_JOINT.to_string(),
            kind: JointType::Fixed,
            origin: Pose {
                xyz: mount.xyz_m,
                rpy: mount.rpy_rad,
            },
            parent: mount_link,
            child: arm_root,
            axis: [1.0, 0.0, 0.0],
            limit: Limit::default(),
        });
        robot.name = arm_robot.name.clone();
        robot.links.extend(arm_robot.links);
        robot.joints.extend(arm_robot.joints);
        build(&robot, arm.to_path_buf(), options)
    }
}

fn read(path: &Path) -> Result<Robot, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    Robot::read(&text, path)
}

fn bad(path: &Path, name: &str, what: impl Into<String>) -> ModelError {
    ModelError::BadValue {
        path: path.to_path_buf(),
        element: "composition",
        name: name.to_string(),
        what: what.into(),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn robots() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
    }

    /// The paper's satellite and LWR, composed from the base data and an arm-only URDF cut
    /// from `satellite_lwr.urdf`, is the same model as the one file, to the last bit.
    #[test]
    fn the_paper_robot_composed_is_the_one_file() {
        let text = std::fs::read_to_string(robots().join("satellite_lwr.urdf")).unwrap();
        // The arm alone: drop the satellite link and the mount joint.
        let start = text.find("<link name=\"satellite\">").unwrap();
        let end = text.find("<link name=\"lwr_base\"/>").unwrap();
        let arm_text = format!("{}{}", &text[..start], &text[end..]);
        let dir = std::env::temp_dir().join(format!("compose-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let arm = dir.join("lwr.urdf");
        std::fs::write(&arm, arm_text).unwrap();
        let options = ModelOptions::accepting(&[crate::PAPER_LINK_4]);
        let one = Model::from_urdf_file(robots().join("satellite_lwr.urdf"), &options).unwrap();
        let base = BaseSpec::Body {
            mass_kg: 150.0,
            inertia_kgm2: [38.0, 0.0, 0.0, 20.0, 0.0, 23.0],
            com_m: [0.0; 3],
        };
        let mount = MountPose {
            xyz_m: [0.25, 0.0, 0.0],
            rpy_rad: [0.0, std::f64::consts::FRAC_PI_2, 0.0],
        };
        let composed = Model::from_composition(&base, &arm, &mount, &options).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(composed.nj(), one.nj());
        let (mut d1, mut d2) = (crate::Data::new(&one), crate::Data::new(&composed));
        let mut cfg = crate::Configuration::neutral(&one);
        cfg.q
            .copy_from_slice(&[0.1, 0.6, -0.2, -1.2, 0.3, 0.8, -0.1]);
        crate::crba(&one, &mut d1, &cfg);
        crate::crba(&composed, &mut d2, &cfg);
        assert_eq!(d1.h, d2.h);
        crate::forward_kinematics(&one, &mut d1, &cfg);
        crate::forward_kinematics(&composed, &mut d2, &cfg);
        assert_eq!(d1.ee.translation, d2.ee.translation);
        assert_eq!(d1.ee.rotation, d2.ee.rotation);
    }

    #[test]
    fn a_clash_of_link_names_is_an_error_naming_the_link() {
        let base = BaseSpec::Urdf {
            path: robots().join("satellite_lwr.urdf"),
            link: None,
        };
        let err = Model::from_composition(
            &base,
            &robots().join("satellite_lwr.urdf"),
            &MountPose::default(),
            &ModelOptions::accepting(&[crate::PAPER_LINK_4]),
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("satellite"), "{err}");
    }
}
