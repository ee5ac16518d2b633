//! Loading a [`Model`] from a URDF file (read by [`document`], our own reader).
//!
//! The URDF root link is the floating base. A root named anything may also be a massless
//! `world` link joined to the real base by a `floating` joint, as some tools write it. Below the
//! base, joints must be `revolute`, `continuous`, `prismatic` or `fixed`; links behind fixed
//! joints (and behind the joints [`ModelOptions::locked_joints`] holds) are merged into the
//! moving body they hang from and stay reachable as frames. A `<mimic>` element is not read:
//! a mimic joint is a joint of its own (as Pinocchio's URDF reader loads it by default). The base frame is moved to
//! the centre of mass of the base (with everything fixed to it), per [`crate::conventions`].

mod base_frame;
mod bodies;
mod composition;
mod document;
mod end_effector;
mod link_inertia;
mod tree;

use crate::spatial::Se3;
use crate::{Model, ModelError};
use base_frame::move_base_to_com;
use bodies::walk;
use document::{JointType, Pose, Robot};
use end_effector::end_effector_frame;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use tree::Tree;

pub use composition::{BASE_LINK, BaseSpec, MOUNT_JOINT, MountPose};

/// Choices that a URDF file does not carry.
#[derive(Clone, Debug, Default)]
pub struct ModelOptions {
    /// Link whose frame is the end effector `x_m` of eq. (2); default: the only leaf link.
    pub ee_link: Option<String>,
    /// Gravity in world (m/s^2); default zero (orbit).
    pub gravity: Vector3<f64>,
    /// Links whose rotational inertia may break the triangle inequality of principal moments
    /// (`I_1 <= I_2 + I_3` and its permutations), which no rigid body satisfies otherwise. An
    /// opt-in for published tables that have such values (the paper's Table I, link 4); each
    /// accepted link is logged as a warning. Every other link with mass must have a positive
    /// definite inertia that satisfies the inequality.
    pub accept_nonphysical_inertia: Vec<String>,
    /// Joints held at a position (rad, or m for a prismatic joint) and merged as fixed joints
    /// are: `(URDF joint name, position)`. Pinocchio's `buildReducedModel` does the same. For
    /// the parts of a robot that the controllers should not see as joints, such as a gripper's
    /// fingers (the Franka Panda's two prismatic ones). Each must be a revolute, continuous or
    /// prismatic joint of the file, at a position within its limits.
    pub locked_joints: Vec<(String, f64)>,
}

impl ModelOptions {
    /// The defaults, accepting the nonphysical inertia of `links` (see
    /// [`ModelOptions::accept_nonphysical_inertia`]).
    pub fn accepting(links: &[&str]) -> Self {
        Self {
            accept_nonphysical_inertia: links.iter().map(|l| l.to_string()).collect(),
            ..Self::default()
        }
    }
}

/// The link of `robots/satellite_lwr.urdf` whose inertia, the paper's Table I value for link 4
/// (0.023, 0.005, 0.002 kg m^2), breaks the triangle inequality; the paper scenarios accept it
/// (README, "Scenario files").
pub const PAPER_LINK_4: &str = "lwr_link_4";

impl Model {
    /// Reads and checks a URDF file.
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        options: &ModelOptions,
    ) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str_at(&text, path, options)
    }

    /// Parses URDF text; errors name `<string>` as the file.
    pub fn from_urdf_str(text: &str, options: &ModelOptions) -> Result<Model, ModelError> {
        Self::from_urdf_str_at(text, Path::new("<string>"), options)
    }

    fn from_urdf_str_at(
        text: &str,
        path: &Path,
        options: &ModelOptions,
    ) -> Result<Model, ModelError> {
        let robot = Robot::read(text, path)?;
        build(&robot, path.to_path_buf(), options)
    }
}

fn bad(path: &Path, element: &'static str, name: &str, what: impl Into<String>) -> ModelError {
    ModelError::BadValue {
        path: path.to_path_buf(),
        element,
        name: name.to_string(),
        what: what.into(),
    }
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn pose(path: &Path, element: &'static str, name: &str, p: &Pose) -> Result<Se3, ModelError> {
    if !finite3(&p.xyz) || !finite3(&p.rpy) {
        return Err(bad(path, element, name, "origin has a non-finite number"));
    }
    Ok(Se3::from_xyz_rpy(p.xyz, p.rpy))
}

/// The model of `robot`: its link tree, the moving bodies with fixed links merged, the base
/// frame at the base's centre of mass, the end effector; errors name `path`.
fn build(robot: &Robot, path: PathBuf, options: &ModelOptions) -> Result<Model, ModelError> {
    let path = path.as_path();
    let tree = Tree::of(robot, path)?;
    for (name, _) in &options.locked_joints {
        match robot.joints.iter().find(|j| &j.name == name) {
            None => {
                return Err(bad(
                    path,
                    "joint",
                    name,
                    "named in `locked_joints`, but the file has no such joint",
                ));
            }
            Some(j)
                if !matches!(
                    j.kind,
                    JointType::Revolute | JointType::Continuous | JointType::Prismatic
                ) =>
            {
                return Err(bad(
                    path,
                    "joint",
                    name,
                    format!(
                        "named in `locked_joints`, but it is a `{}` joint (only revolute, continuous and prismatic joints can be locked)",
                        j.kind.as_str()
                    ),
                ));
            }
            Some(_) => {}
        }
    }
    let mut walked = walk(robot, &tree, path, options)?;
    // The walk numbers bodies in depth-first preorder (parents first, each subtree contiguous).
    if let Some(li) = (0..robot.links.len()).find(|&i| !walked.visited[i] && i != tree.root) {
        return Err(ModelError::Disconnected {
            path: path.to_path_buf(),
            link: robot.links[li].name.clone(),
            root: robot.links[tree.base_link].name.clone(),
        });
    }
    move_base_to_com(&mut walked.bodies, &mut walked.frames, path)?;
    let ee_frame = end_effector_frame(
        robot,
        &tree,
        &walked.visited,
        &walked.frames,
        options.ee_link.as_ref(),
        path,
    )?;
    for name in &options.accept_nonphysical_inertia {
        if !robot.links.iter().any(|l| &l.name == name) {
            return Err(bad(
                path,
                "link",
                name,
                "named in `accept_nonphysical_inertia`, but the file has no such link",
            ));
        }
    }
    if !options.gravity.iter().all(|g| g.is_finite()) {
        return Err(bad(path, "option", "gravity", "must be finite"));
    }
    Ok(Model {
        name: robot.name.clone(),
        bodies: walked.bodies,
        frames: walked.frames,
        ee_frame,
        gravity: options.gravity,
        joint_limits: walked.joint_limits,
        effort_limits: walked.effort_limits,
        velocity_limits: walked.velocity_limits,
        nonphysical_inertia: walked.nonphysical_inertia,
    })
}
