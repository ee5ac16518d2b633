use crate::spatial::{Force, Inertia, Motion, Se3};
use nalgebra::Vector3;

/// One moving body of the tree: the floating base (index 0) or a link behind a revolute,
/// continuous or prismatic joint.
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
    /// Unit joint axis in this body's frame (URDF `<axis>`): the rotation axis of a revolute
    /// joint, the direction of travel of a prismatic one; unused for the base.
    pub axis: Vector3<f64>,
    /// What the joint's coordinate moves (unused for the base).
    pub kind: JointKind,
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

/// The one degree of freedom of a joint below the base, and its motion subspace `S` in the
/// body frame (Featherstone's `[angular; linear]`, [`crate::conventions`]): `S = [axis; 0]`
/// for a rotation (URDF `revolute` and `continuous`; the coordinate in rad, its force in N m),
/// `S = [0; axis]` for a translation along the axis (URDF `prismatic`; m, N). The joint's
/// coordinate is zero at the URDF `<origin>`, as in URDF.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
}

impl Body {
    /// `S qdot`: the twist the joint adds at rate `rate` (rad/s or m/s), body frame.
    #[inline]
    pub fn joint_motion(&self, rate: f64) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion::new(self.axis * rate, Vector3::zeros()),
            JointKind::Prismatic => Motion::new(Vector3::zeros(), self.axis * rate),
        }
    }

    /// `S^T f`: the joint's share of a body-frame wrench (N m or N).
    #[inline]
    pub fn project(&self, f: &Force) -> f64 {
        match self.kind {
            JointKind::Revolute => self.axis.dot(&f.angular),
            JointKind::Prismatic => self.axis.dot(&f.linear),
        }
    }

    /// Adds `S qddot` (or any `S x`) to a body-frame motion in place.
    #[inline]
    pub fn add_joint_motion(&self, m: &mut Motion, x: f64) {
        match self.kind {
            JointKind::Revolute => m.angular += self.axis * x,
            JointKind::Prismatic => m.linear += self.axis * x,
        }
    }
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

/// The robot: a floating base carrying a tree of 1-dof joints (revolute and prismatic).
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
    /// Joint position limits (rad, or m for a prismatic joint) as read from the URDF, for users
    /// and checks; the dynamics do not enforce them.
    pub joint_limits: Vec<(f64, f64)>,
    /// Joint torque limits (N m, or N for a prismatic joint; URDF `<limit effort>`; `inf` where
    /// the file gives none). The
    /// dynamics do not enforce them; the hardware bridge does, on what it sends.
    pub effort_limits: Vec<f64>,
    /// Joint rate limits (rad/s or m/s, URDF `<limit velocity>`; `inf` where none), as above.
    pub velocity_limits: Vec<f64>,
    /// Links loaded although their inertia is not a rigid body's, as the options allowed
    /// ([`crate::ModelOptions::accept_nonphysical_inertia`]), each with what is wrong with it:
    /// for the caller to warn about.
    pub nonphysical_inertia: Vec<String>,
}

impl Model {
    /// Number of joints (revolute and prismatic; fixed and locked joints are not joints here).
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
