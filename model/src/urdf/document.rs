//! The part of a URDF document the model is built from, and its reader (on `roxmltree`).
//!
//! Why our own: `urdf-rs` 0.10 pulled three XML parsers (RustyXML, quick-xml, serde-xml-rs with
//! xml-rs), `regex` and thiserror 1, about 40 s of a clean build, to read one small file at
//! start-up. `roxmltree` is a read-only DOM in one small crate (and `memchr`, already in the
//! tree); this file reads from it the subset of URDF the builder uses.
//!
//! What is read, with the defaults of the URDF spec (<http://wiki.ros.org/urdf/XML>), which are
//! also what `urdf-rs` 0.10 did:
//! - The `<link>` and `<joint>` children of the root `<robot>`, in file order; other elements
//!   (`<material>`, `<gazebo>`, `<transmission>`, a link's `<visual>` and `<collision>`) and
//!   unknown attributes are ignored. `<robot name>` may be missing (empty name).
//! - `<link name>`; no `<inertial>` is a massless link (zero mass and inertia). An `<inertial>`
//!   needs `<mass value>` and `<inertia>` with all six of `ixx ixy ixz iyy iyz izz`.
//! - `<origin>` (of a joint or an inertial): missing is the identity; its `xyz` and `rpy` are
//!   `0 0 0` when missing, else exactly three numbers.
//! - `<joint name type>`, `<parent link>`, `<child link>`; `type` is one URDF defines (revolute,
//!   continuous, prismatic, fixed, floating, planar, and spherical, which `urdf-rs` also read);
//!   the builder decides which it accepts. No `<axis>` is `1 0 0`; an `<axis>` needs `xyz`.
//! - `<limit>`: missing is all zero. Up to URDF 1.1 (`<robot version>`, 1.0 when missing) a
//!   `<limit>` needs `velocity`, and `lower`, `upper`, `effort` are 0 when missing; from 1.2 a
//!   missing one is no limit (`-inf`, `inf`), and NaN, negative `effort` or `velocity`, and
//!   `upper < lower` are errors (as `urdf-rs` 0.10 did).
//! - URDF 1.1's `<origin quat_xyzw>` (which `urdf-rs` turned into `rpy`) is not read: from 1.1
//!   on it is an error, before it is ignored (as urdfdom and `urdf-rs` ignore it).
//!
//! Numbers are `str::parse::<f64>` of the trimmed text, so `inf` and `NaN` parse: the builder
//! rejects non-finite values where a model cannot have them. Unlike `urdf-rs`, a vector with a
//! word among its numbers (`xyz="1 a 2 3"`) is an error, not the numbers around it, and an
//! element given twice where URDF allows one (two `<origin>`) is an error, not one of them,
//! and so is a `<robot version>` that is not `major.minor` (`urdf-rs` took it as 1.0).
//! Errors name the link or joint, the element and attribute, and the line.

mod element;

use crate::ModelError;
use element::{Owner, line};
use roxmltree::{Document, Node};
use std::path::Path;

/// A URDF `<robot>`: its name, links and joints in file order.
#[derive(Clone, Debug)]
pub(super) struct Robot {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
}

/// A `<link>`: its name and inertial properties.
#[derive(Clone, Debug)]
pub(super) struct Link {
    pub name: String,
    pub inertial: Inertial,
}

/// A link's `<inertial>`: mass (kg) and rotational inertia (kg m^2) about the centre of mass,
/// in the frame `origin` (in the link frame). Zero when the link has no `<inertial>`.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Inertial {
    pub origin: Pose,
    pub mass: f64,
    pub inertia: InertiaMatrix,
}

/// The six entries of `<inertia>`.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct InertiaMatrix {
    pub ixx: f64,
    pub ixy: f64,
    pub ixz: f64,
    pub iyy: f64,
    pub iyz: f64,
    pub izz: f64,
}

/// An `<origin>`: translation (m) and roll, pitch, yaw (rad); the identity when missing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Pose {
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
}

/// A `<joint>` between the links named `parent` and `child`.
#[derive(Clone, Debug)]
pub(super) struct Joint {
    pub name: String,
    pub kind: JointType,
    /// The joint frame in the parent link's frame.
    pub origin: Pose,
    pub parent: String,
    pub child: String,
    /// In the joint frame; `1 0 0` when missing.
    pub axis: [f64; 3],
    pub limit: Limit,
}

/// The types of joint URDF defines (`spherical` as `urdf-rs` read it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum JointType {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
    Spherical,
}

impl JointType {
    const ALL: [JointType; 7] = [
        JointType::Revolute,
        JointType::Continuous,
        JointType::Prismatic,
        JointType::Fixed,
        JointType::Floating,
        JointType::Planar,
        JointType::Spherical,
    ];

    /// The `type` attribute's value for this type.
    pub fn as_str(self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
            JointType::Floating => "floating",
            JointType::Planar => "planar",
            JointType::Spherical => "spherical",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.as_str() == s)
    }
}

/// A joint's `<limit>`: position (rad or m), effort (N m or N), velocity (rad/s or m/s).
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Limit {
    pub lower: f64,
    pub upper: f64,
    pub effort: f64,
    pub velocity: f64,
}

/// `<robot version>`, `major.minor`.
type Version = (u32, u32);

impl Robot {
    /// Reads URDF `text`; errors name `path` as the file.
    pub fn read(text: &str, path: &Path) -> Result<Robot, ModelError> {
        let unreadable = |message: String| ModelError::Read {
            path: path.to_path_buf(),
            message,
        };
        let doc = Document::parse(text).map_err(|e| unreadable(e.to_string()))?;
        let root = doc.root_element();
        if root.tag_name().name() != "robot" {
            return Err(unreadable(format!(
                "line {}: the root element is <{}>, not <robot>",
                line(root),
                root.tag_name().name()
            )));
        }
        let version = version(root).map_err(unreadable)?;
        let mut robot = Robot {
            name: root.attribute("name").unwrap_or_default().to_string(),
            links: Vec::new(),
            joints: Vec::new(),
        };
        for node in root.children().filter(Node::is_element) {
            let tag = node.tag_name().name();
            if tag != "link" && tag != "joint" {
                continue;
            }
            let Some(name) = node.attribute("name") else {
                return Err(unreadable(format!(
                    "line {}: <{tag}> needs a `name` attribute",
                    line(node)
                )));
            };
            if tag == "link" {
                let owner = Owner::new(path, "link", name);
                robot.links.push(Link {
                    name: name.to_string(),
                    inertial: inertial(&owner, node, version)?,
                });
            } else {
                let owner = Owner::new(path, "joint", name);
                robot.joints.push(joint(&owner, node, version)?);
            }
        }
        Ok(robot)
    }
}

/// `<robot version="major.minor">`; 1.0 when missing.
fn version(root: Node) -> Result<Version, String> {
    let Some(v) = root.attribute("version") else {
        return Ok((1, 0));
    };
    v.trim()
        .split_once('.')
        .and_then(|(major, minor)| Some((major.parse().ok()?, minor.parse().ok()?)))
        .ok_or_else(|| {
            format!(
                "line {}: <robot version=\"{v}\">: not a URDF version (`major.minor`, e.g. 1.0)",
                line(root)
            )
        })
}

fn inertial(owner: &Owner, link: Node, version: Version) -> Result<Inertial, ModelError> {
    let Some(node) = owner.child(link, "inertial")? else {
        return Ok(Inertial::default());
    };
    let mass = owner.required_child(node, "mass")?;
    let t = owner.required_child(node, "inertia")?;
    let entry = |name| owner.required_number(t, name);
    Ok(Inertial {
        origin: pose(owner, node, version)?,
        mass: owner.required_number(mass, "value")?,
        inertia: InertiaMatrix {
            ixx: entry("ixx")?,
            ixy: entry("ixy")?,
            ixz: entry("ixz")?,
            iyy: entry("iyy")?,
            iyz: entry("iyz")?,
            izz: entry("izz")?,
        },
    })
}

/// The `<origin>` child of `parent`; the identity when missing.
fn pose(owner: &Owner, parent: Node, version: Version) -> Result<Pose, ModelError> {
    let Some(node) = owner.child(parent, "origin")? else {
        return Ok(Pose::default());
    };
    if version >= (1, 1) && node.has_attribute("quat_xyzw") {
        return Err(owner.error(
            node,
            "<origin quat_xyzw>: not supported; give the rotation as `rpy`",
        ));
    }
    Ok(Pose {
        xyz: owner.vec3(node, "xyz")?.unwrap_or_default(),
        rpy: owner.vec3(node, "rpy")?.unwrap_or_default(),
    })
}

fn joint(owner: &Owner, node: Node, version: Version) -> Result<Joint, ModelError> {
    let kind = owner.attribute(node, "type")?;
    let kind = JointType::parse(kind.trim()).ok_or_else(|| {
        let known: Vec<_> = JointType::ALL.iter().map(|t| t.as_str()).collect();
        owner.error(
            node,
            format!(
                "<joint type=\"{kind}\">: unknown joint type (URDF has {})",
                known.join(", ")
            ),
        )
    })?;
    let link_of = |tag| {
        let n = owner.required_child(node, tag)?;
        owner.attribute(n, "link").map(str::to_string)
    };
    let axis = match owner.child(node, "axis")? {
        Some(a) => owner.required_vec3(a, "xyz")?,
        None => [1.0, 0.0, 0.0],
    };
    Ok(Joint {
        name: owner.name.to_string(),
        kind,
        origin: pose(owner, node, version)?,
        parent: link_of("parent")?,
        child: link_of("child")?,
        axis,
        limit: limit(owner, node, version)?,
    })
}

/// The joint's `<limit>`, with the defaults and checks of `version` (see the module doc).
fn limit(owner: &Owner, joint: Node, version: Version) -> Result<Limit, ModelError> {
    let Some(node) = owner.child(joint, "limit")? else {
        return Ok(Limit::default());
    };
    if version < (1, 2) {
        let or_zero = |name| Ok::<_, ModelError>(owner.number(node, name)?.unwrap_or(0.0));
        return Ok(Limit {
            lower: or_zero("lower")?,
            upper: or_zero("upper")?,
            effort: or_zero("effort")?,
            velocity: owner.required_number(node, "velocity")?,
        });
    }
    let get = |name, missing: f64| {
        let v = owner.number(node, name)?.unwrap_or(missing);
        if v.is_nan() {
            return Err(owner.error(node, format!("<limit {name}>: must be a number, got NaN")));
        }
        Ok(v)
    };
    let l = Limit {
        lower: get("lower", f64::NEG_INFINITY)?,
        upper: get("upper", f64::INFINITY)?,
        effort: get("effort", f64::INFINITY)?,
        velocity: get("velocity", f64::INFINITY)?,
    };
    for (name, v) in [("effort", l.effort), ("velocity", l.velocity)] {
        if v < 0.0 {
            return Err(owner.error(node, format!("<limit {name}=\"{v}\">: must be >= 0")));
        }
    }
    if l.upper < l.lower {
        return Err(owner.error(
            node,
            format!(
                "<limit upper=\"{}\" lower=\"{}\">: upper is below lower",
                l.upper, l.lower
            ),
        ));
    }
    Ok(l)
}

#[cfg(test)]
mod tests;
