//! The moving bodies of a URDF tree: a depth-first walk from the floating base that starts a
//! body at each revolute, continuous or prismatic joint and merges the links behind fixed
//! joints, and behind joints the options lock, into the body they hang from (their inertias
//! summed, each link kept as a [`Frame`]).

use super::document::{Joint, JointType, Robot};
use super::link_inertia::link_inertia;
use super::tree::Tree;
use super::{bad, finite3, pose};
use crate::kinematics::joint_motion_transform;
use crate::spatial::{Inertia, Se3};
use crate::{AxisKind, Body, Frame, JointKind, ModelError, ModelOptions};
use nalgebra::Vector3;
use std::path::Path;

/// What the walk makes: bodies parents first (the base is body 0), frames, per-joint limits.
pub(super) struct Bodies {
    pub bodies: Vec<Body>,
    pub frames: Vec<Frame>,
    /// `(lower, upper)` (rad) per joint; infinite for continuous joints.
    pub joint_limits: Vec<(f64, f64)>,
    pub effort_limits: Vec<f64>,
    pub velocity_limits: Vec<f64>,
    /// The accepted links whose inertia no rigid body has, with why.
    pub nonphysical_inertia: Vec<String>,
    /// Which links the walk reached.
    pub visited: Vec<bool>,
}

/// Walks `tree` from its base; errors name the file and the link or joint.
pub(super) fn walk(
    robot: &Robot,
    tree: &Tree,
    path: &Path,
    options: &ModelOptions,
) -> Result<Bodies, ModelError> {
    let mut out = Bodies {
        bodies: vec![Body {
            name: robot.links[tree.base_link].name.clone(),
            parent: None,
            placement: Se3::identity(),
            axis: Vector3::z(),
            kind: JointKind::Revolute,
            axis_kind: AxisKind::General,
            placement_is_translation: true,
            inertia: Inertia::zero(),
            joint_name: String::new(),
            parent_link: String::new(),
        }],
        frames: Vec::new(),
        joint_limits: Vec::new(),
        effort_limits: Vec::new(),
        velocity_limits: Vec::new(),
        nonphysical_inertia: Vec::new(),
        visited: vec![false; robot.links.len()],
    };
    // Depth-first preorder, children in file order (Pinocchio's joint order), so bodies come
    // parents first. Entries: (link, body it hangs from, link pose in that body, the URDF
    // parent link's name, the moving joint that leads to it, if any). A moving joint's body is
    // made when its link is reached, so that a joint's whole subtree is numbered before its
    // next sibling.
    let mut stack = vec![(tree.base_link, 0usize, Se3::identity(), String::new(), None)];
    while let Some((li, parent_body, x, parent_link, moving)) = stack.pop() {
        let (bi, x_link) = match moving {
            Some(j) => {
                out.add_moving(path, &robot.joints[j], parent_body, x)?;
                (out.bodies.len() - 1, Se3::identity())
            }
            None => (parent_body, x),
        };
        out.visited[li] = true;
        let link = &robot.links[li];
        let inertia = link_inertia(
            path,
            link,
            &options.accept_nonphysical_inertia,
            &mut out.nonphysical_inertia,
        )?;
        out.bodies[bi].inertia += x_link.act_inertia(&inertia);
        out.frames.push(Frame {
            name: link.name.clone(),
            body: bi,
            placement: x_link,
            parent_link,
        });
        // Reverse so that the first child in the file is expanded first.
        for &j in tree.children[li].iter().rev() {
            let joint = &robot.joints[j];
            let child = tree.link_index[joint.child.as_str()];
            let x_joint = x_link * pose(path, "joint", &joint.name, &joint.origin)?;
            let locked = options
                .locked_joints
                .iter()
                .find(|(name, _)| name == &joint.name);
            let parent = joint.parent.clone();
            match (joint.kind, locked) {
                (JointType::Fixed, _) => stack.push((child, bi, x_joint, parent, None)),
                (
                    JointType::Revolute | JointType::Continuous | JointType::Prismatic,
                    Some(lock),
                ) => {
                    let x_locked = x_joint * locked_motion(path, joint, lock.1)?;
                    stack.push((child, bi, x_locked, parent, None));
                }
                (JointType::Revolute | JointType::Continuous | JointType::Prismatic, None) => {
                    stack.push((child, bi, x_joint, parent, Some(j)));
                }
                (other, _) => {
                    return Err(ModelError::UnsupportedJoint {
                        path: path.to_path_buf(),
                        joint: joint.name.clone(),
                        kind: other.as_str().to_string(),
                    });
                }
            }
        }
    }
    Ok(out)
}

impl Bodies {
    /// A body behind the revolute, continuous or prismatic `joint`, child of body `parent`, its
    /// joint frame at `placement` in the parent's frame; with the joint's limits.
    fn add_moving(
        &mut self,
        path: &Path,
        joint: &Joint,
        parent: usize,
        placement: Se3,
    ) -> Result<(), ModelError> {
        let axis = unit_axis(path, joint)?;
        self.effort_limits
            .push(rate_limit(path, &joint.name, "effort", joint.limit.effort)?);
        self.velocity_limits.push(rate_limit(
            path,
            &joint.name,
            "velocity",
            joint.limit.velocity,
        )?);
        let limits = if joint.kind == JointType::Continuous {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (joint.limit.lower, joint.limit.upper)
        };
        self.bodies.push(Body {
            name: joint.child.clone(),
            parent: Some(parent),
            placement,
            axis,
            kind: joint_kind(joint.kind),
            axis_kind: AxisKind::of(&axis),
            placement_is_translation: false,
            inertia: Inertia::zero(),
            joint_name: joint.name.clone(),
            parent_link: joint.parent.clone(),
        });
        self.joint_limits.push(limits);
        Ok(())
    }
}

/// A joint's `<limit effort>` (N m) or `velocity` (rad/s): a positive bound, or none (`inf`)
/// where the file gives 0 or leaves it out (URDF makes both optional for continuous joints).
pub(super) fn rate_limit(path: &Path, joint: &str, key: &str, v: f64) -> Result<f64, ModelError> {
    if !(v.is_finite() && v >= 0.0) {
        return Err(bad(
            path,
            "joint",
            joint,
            format!("limit {key} must be finite and >= 0, got {v}"),
        ));
    }
    Ok(if v == 0.0 { f64::INFINITY } else { v })
}

/// The model's kind of a movable URDF joint.
fn joint_kind(t: JointType) -> JointKind {
    if t == JointType::Prismatic {
        JointKind::Prismatic
    } else {
        JointKind::Revolute
    }
}

/// The joint's `<axis>`, normalized; a zero or non-finite axis is an error naming the joint.
fn unit_axis(path: &Path, joint: &Joint) -> Result<Vector3<f64>, ModelError> {
    let a = joint.axis;
    let axis = Vector3::from(a);
    let n = axis.norm();
    if !finite3(&a) || n < 1e-12 {
        return Err(ModelError::BadAxis {
            path: path.to_path_buf(),
            joint: joint.name.clone(),
            axis: a,
        });
    }
    Ok(axis / n)
}

/// The motion of `joint` held at `position` (rad, or m for a prismatic joint), to be merged
/// like a fixed joint's; the position must be finite and within the joint's `<limit>` (a
/// continuous joint has none).
fn locked_motion(path: &Path, joint: &Joint, position: f64) -> Result<Se3, ModelError> {
    let axis = unit_axis(path, joint)?;
    let limited = joint.kind != JointType::Continuous;
    let (lo, hi) = (joint.limit.lower, joint.limit.upper);
    if !position.is_finite() || (limited && !(lo <= position && position <= hi)) {
        return Err(bad(
            path,
            "joint",
            &joint.name,
            format!(
                "locked at {position}, outside its limits [{lo}, {hi}] (a locked joint is held at a position it can reach)"
            ),
        ));
    }
    Ok(joint_motion_transform(
        joint_kind(joint.kind),
        &axis,
        position,
    ))
}
