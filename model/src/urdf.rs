//! Loading a [`Model`] from a URDF file (`urdf-rs`).
//!
//! The URDF root link is the floating base. A root named anything may also be a massless
//! `world` link joined to the real base by a `floating` joint, as some tools write it. Below the
//! base, joints must be `revolute`, `continuous` or `fixed`; links behind fixed joints are merged
//! into the moving body they hang from and stay reachable as frames. The base frame is moved to
//! the centre of mass of the base (with everything fixed to it), per [`crate::conventions`].

use crate::spatial::{Inertia, Se3};
use crate::{AxisKind, Body, Frame, Model, ModelError};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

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
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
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

fn pose(
    path: &Path,
    element: &'static str,
    name: &str,
    p: &urdf_rs::Pose,
) -> Result<Se3, ModelError> {
    if !finite3(&p.xyz.0) || !finite3(&p.rpy.0) {
        return Err(bad(path, element, name, "origin has a non-finite number"));
    }
    Ok(Se3::from_xyz_rpy(p.xyz.0, p.rpy.0))
}

/// Relative slack of the physical checks on principal moments (rounding in a file's decimals).
const INERTIA_TOL: f64 = 1e-9;

/// The link's inertia in the link frame, checked: finite, non-negative mass; for a link with
/// mass, a positive definite rotational inertia about the centre of mass whose principal
/// moments satisfy the triangle inequality (`I_max <= I_a + I_b`: a rigid body's moments are
/// sums of `m (y^2 + z^2)` and alike, so one can never exceed the other two), unless the link is
/// in `accept` (then a warning). A massless link must have no inertia at all.
fn link_inertia(
    path: &Path,
    link: &urdf_rs::Link,
    accept: &[String],
    accepted: &mut Vec<String>,
) -> Result<Inertia, ModelError> {
    let inertial = &link.inertial;
    let m = inertial.mass.value;
    if !m.is_finite() || m < 0.0 {
        return Err(bad(
            path,
            "link",
            &link.name,
            format!("mass must be finite and >= 0, got {m}"),
        ));
    }
    let t = &inertial.inertia;
    let ic = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    if ic.iter().any(|x| !x.is_finite()) {
        return Err(bad(
            path,
            "link",
            &link.name,
            "inertia has a non-finite entry",
        ));
    }
    let eig = SymmetricEigen::new(ic).eigenvalues;
    let mut moments = [eig[0], eig[1], eig[2]];
    moments.sort_by(f64::total_cmp);
    let scale = ic.abs().max();
    if m == 0.0 {
        if scale > 0.0 {
            return Err(bad(
                path,
                "link",
                &link.name,
                format!(
                    "a massless link must have zero inertia, got principal moments {moments:?} kg m^2"
                ),
            ));
        }
    } else if moments[0] <= INERTIA_TOL * scale {
        return Err(bad(
            path,
            "link",
            &link.name,
            format!(
                "inertia is not positive definite (principal moments {moments:?} kg m^2; a body of mass {m} kg has three positive ones)"
            ),
        ));
    } else if moments[2] > (moments[0] + moments[1]) * (1.0 + INERTIA_TOL) {
        let what = format!(
            "inertia violates the triangle inequality: principal moment {} > {} + {} kg m^2 (no rigid body has it)",
            moments[2], moments[0], moments[1]
        );
        if !accept.iter().any(|a| a == &link.name) {
            return Err(bad(
                path,
                "link",
                &link.name,
                format!("{what}; list the link in `accept_nonphysical_inertia` to load it anyway"),
            ));
        }
        accepted.push(format!("link `{}`: {what}", link.name));
    }
    let o = pose(path, "link", &link.name, &inertial.origin)?;
    let ic_link = o.rotation * ic * o.rotation.transpose();
    Ok(Inertia::from_com(m, o.translation, &ic_link))
}

/// A joint's `<limit effort>` (N m) or `velocity` (rad/s): a positive bound, or none (`inf`)
/// where the file gives 0 or leaves it out (URDF makes both optional for continuous joints).
fn rate_limit(path: &Path, joint: &str, key: &str, v: f64) -> Result<f64, ModelError> {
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

fn build(
    robot: &urdf_rs::Robot,
    path: PathBuf,
    options: &ModelOptions,
) -> Result<Model, ModelError> {
    let path = path.as_path();
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(bad(path, "link", &l.name, "defined twice"));
        }
    }
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        let lookup = |name: &str| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| ModelError::UnknownLink {
                    path: path.to_path_buf(),
                    joint: joint.name.clone(),
                    link: name.to_string(),
                })
        };
        let p = lookup(&joint.parent.link)?;
        let c = lookup(&joint.child.link)?;
        if parent_joint[c].replace(j).is_some() {
            return Err(ModelError::MultipleParents {
                path: path.to_path_buf(),
                link: joint.child.link.clone(),
            });
        }
        children[p].push(j);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    let root = match roots.as_slice() {
        [] => {
            return Err(ModelError::NoRoot {
                path: path.to_path_buf(),
            });
        }
        [r] => *r,
        many => {
            return Err(ModelError::MultipleRoots {
                path: path.to_path_buf(),
                roots: many
                    .iter()
                    .map(|&i| robot.links[i].name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
    };
    // A `world` root with a single floating joint to the real base.
    let base_link = match children[root].as_slice() {
        [j] if robot.joints[*j].joint_type == urdf_rs::JointType::Floating => {
            link_index[robot.joints[*j].child.link.as_str()]
        }
        _ => root,
    };

    let mut bodies = vec![Body {
        name: robot.links[base_link].name.clone(),
        parent: None,
        placement: Se3::identity(),
        axis: Vector3::z(),
        axis_kind: AxisKind::General,
        placement_is_translation: true,
        inertia: Inertia::zero(),
        joint_name: String::new(),
    }];
    let mut frames = Vec::new();
    let mut joint_limits = Vec::new();
    let mut nonphysical_inertia = Vec::new();
    let (mut effort_limits, mut velocity_limits) = (Vec::new(), Vec::new());
    let mut visited = vec![false; robot.links.len()];
    // Depth-first, so bodies come parents first. Entries: (link, body, link pose in body).
    let mut stack = vec![(base_link, 0usize, Se3::identity())];
    while let Some((li, bi, x_link)) = stack.pop() {
        visited[li] = true;
        let link = &robot.links[li];
        let inertia = link_inertia(
            path,
            link,
            &options.accept_nonphysical_inertia,
            &mut nonphysical_inertia,
        )?;
        bodies[bi].inertia += x_link.act_inertia(&inertia);
        frames.push(Frame {
            name: link.name.clone(),
            body: bi,
            placement: x_link,
        });
        // Reverse so that the first child in the file is expanded first.
        for &j in children[li].iter().rev() {
            let joint = &robot.joints[j];
            let child = link_index[joint.child.link.as_str()];
            let x_joint = x_link * pose(path, "joint", &joint.name, &joint.origin)?;
            match joint.joint_type {
                urdf_rs::JointType::Fixed => stack.push((child, bi, x_joint)),
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    let a = joint.axis.xyz.0;
                    let axis = Vector3::from(a);
                    let n = axis.norm();
                    if !finite3(&a) || n < 1e-12 {
                        return Err(ModelError::BadAxis {
                            path: path.to_path_buf(),
                            joint: joint.name.clone(),
                            axis: a,
                        });
                    }
                    effort_limits.push(rate_limit(
                        path,
                        &joint.name,
                        "effort",
                        joint.limit.effort,
                    )?);
                    velocity_limits.push(rate_limit(
                        path,
                        &joint.name,
                        "velocity",
                        joint.limit.velocity,
                    )?);
                    let limits = if joint.joint_type == urdf_rs::JointType::Continuous {
                        (f64::NEG_INFINITY, f64::INFINITY)
                    } else {
                        (joint.limit.lower, joint.limit.upper)
                    };
                    bodies.push(Body {
                        name: joint.child.link.clone(),
                        parent: Some(bi),
                        placement: x_joint,
                        axis: axis / n,
                        axis_kind: AxisKind::of(&(axis / n)),
                        placement_is_translation: false,
                        inertia: Inertia::zero(),
                        joint_name: joint.name.clone(),
                    });
                    joint_limits.push(limits);
                    stack.push((child, bodies.len() - 1, Se3::identity()));
                }
                ref other => {
                    return Err(ModelError::UnsupportedJoint {
                        path: path.to_path_buf(),
                        joint: joint.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    });
                }
            }
        }
    }
    // The stack visits in depth-first preorder, but pushes of siblings can interleave body
    // indices with their subtrees only in valid (parent-first) order, since a body is created
    // when its joint is expanded from an already-created parent.
    if let Some(li) = (0..robot.links.len()).find(|&i| !visited[i] && i != root) {
        return Err(ModelError::Disconnected {
            path: path.to_path_buf(),
            link: robot.links[li].name.clone(),
            root: robot.links[base_link].name.clone(),
        });
    }

    // Move the base frame to the base centre of mass.
    let base = &bodies[0];
    let c0 = match base.inertia.com() {
        Some(c) => c,
        None => {
            return Err(ModelError::MasslessBase {
                path: path.to_path_buf(),
                link: base.name.clone(),
            });
        }
    };
    let shift = Se3::new(Matrix3::identity(), -c0);
    bodies[0].inertia = shift.act_inertia(&bodies[0].inertia);
    for b in bodies.iter_mut().skip(1) {
        if b.parent == Some(0) {
            b.placement = shift * b.placement;
        }
    }
    for f in frames.iter_mut().filter(|f| f.body == 0) {
        f.placement = shift * f.placement;
    }
    for b in bodies.iter_mut() {
        b.placement_is_translation = b.placement.rotation == Matrix3::identity();
    }

    let ee_frame = match &options.ee_link {
        Some(name) => frames.iter().position(|f| &f.name == name).ok_or_else(|| {
            ModelError::UnknownEndEffector {
                path: path.to_path_buf(),
                link: name.clone(),
            }
        })?,
        None => {
            let leaves: Vec<&str> = (0..robot.links.len())
                .filter(|&i| visited[i] && children[i].is_empty())
                .map(|i| robot.links[i].name.as_str())
                .collect();
            match leaves.as_slice() {
                [one] => frames.iter().position(|f| f.name == *one).unwrap_or(0),
                _ => {
                    return Err(ModelError::AmbiguousEndEffector {
                        path: path.to_path_buf(),
                        leaves: leaves.join(", "),
                    });
                }
            }
        }
    };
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
        bodies,
        frames,
        ee_frame,
        gravity: options.gravity,
        joint_limits,
        effort_limits,
        velocity_limits,
        nonphysical_inertia,
    })
}
