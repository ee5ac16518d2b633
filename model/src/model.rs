use crate::spatial::{Inertia, Se3};
use nalgebra::Vector3;

/// One moving body of the tree: the floating base (index 0) or a link behind a revolute joint.
///
/// Links joined by fixed joints are merged into the moving body they hang from (their
/// inertias summed), and remain reachable as [`Frame`]s.
#[derive(Clone, Debug)]
pub struct Body {
    pub name: String,
    /// Index of the parent body; `None` only for the floating base.
    pub parent: Option<usize>,
    /// Pose of this body's joint frame in the parent body frame at `q = 0` (URDF `<origin>`,
    /// composed with any fixed joints in between).
    pub placement: Se3,
    /// Unit rotation axis in this body's frame (URDF `<axis>`); unused for the base.
    pub axis: Vector3<f64>,
    /// Whether `axis` is a coordinate axis (a fast path for the joint rotation).
    pub axis_kind: AxisKind,
    /// Whether `placement.rotation` is exactly the identity (a fast path for CRBA: with a
    /// coordinate axis, the body-to-parent transform is then one plane rotation and a shift).
    pub placement_is_translation: bool,
    /// Spatial inertia in this body's frame.
    pub inertia: Inertia,
    /// Name of the URDF joint that moves this body (empty for the base).
    pub joint_name: String,
    /// Name of the URDF link that joint hangs from (empty for the base): a link of the parent
    /// body, which may be merged into it behind fixed joints (a [`Frame`] of the parent). The
    /// recording's `/tf` draws the URDF's own tree with it.
    pub parent_link: String,
}

/// A joint axis that is `sign * e_index` (the common URDF case), or any other unit vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AxisKind {
    Coordinate { index: usize, sign: f64 },
    General,
}

impl AxisKind {
    pub fn of(axis: &Vector3<f64>) -> Self {
        for index in 0..3 {
            let others = (0..3).filter(|&j| j != index).all(|j| axis[j] == 0.0);
            if others && axis[index].abs() == 1.0 {
                return AxisKind::Coordinate {
                    index,
                    sign: axis[index],
                };
            }
        }
        AxisKind::General
    }
}

/// A named frame (a URDF link) rigidly attached to a body.
#[derive(Clone, Debug)]
pub struct Frame {
    pub name: String,
    pub body: usize,
    /// Pose of the frame in the body frame.
    pub placement: Se3,
    /// The URDF link this one hangs from (empty for the root link): for a link merged into
    /// its body behind a fixed joint, another frame of the same body.
    pub parent_link: String,
}

/// The robot: a floating base carrying a tree of revolute joints.
///
/// Joint `j` (0-based) moves body `j + 1`; bodies are stored parents first. Generalized
/// vectors have `nv = 6 + nj` entries in the paper's order (see [`crate::conventions`]).
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub bodies: Vec<Body>,
    pub frames: Vec<Frame>,
    /// Frame whose pose and velocity are the paper's `x_m`, `xdot_m` (eq. 2).
    pub ee_frame: usize,
    /// Gravitational acceleration in the world frame (m/s^2). Zero by default: orbit.
    pub gravity: Vector3<f64>,
    /// Joint position limits (rad) as read from the URDF, for users and checks; the dynamics
    /// do not enforce them.
    pub joint_limits: Vec<(f64, f64)>,
    /// Joint torque limits (N m, URDF `<limit effort>`; `inf` where the file gives none). The
    /// dynamics do not enforce them; the hardware bridge does, on what it sends.
    pub effort_limits: Vec<f64>,
    /// Joint rate limits (rad/s, URDF `<limit velocity>`; `inf` where none), as above.
    pub velocity_limits: Vec<f64>,
    /// Links loaded although their inertia is not a rigid body's, as the options allowed
    /// ([`crate::ModelOptions::accept_nonphysical_inertia`]), each with what is wrong with it:
    /// for the caller to warn about.
    pub nonphysical_inertia: Vec<String>,
}

impl Model {
    /// Number of revolute joints.
    pub fn nj(&self) -> usize {
        self.bodies.len() - 1
    }

    /// Number of velocity coordinates: 6 for the base plus one per joint.
    pub fn nv(&self) -> usize {
        6 + self.nj()
    }

    /// Index of a frame by URDF link name.
    pub fn frame_id(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }

    /// Whether body `ancestor` lies on the path from the base to body `body` (inclusive).
    pub fn supports(&self, ancestor: usize, body: usize) -> bool {
        let mut b = Some(body);
        while let Some(i) = b {
            if i == ancestor {
                return true;
            }
            b = self.bodies[i].parent;
        }
        false
    }
}
