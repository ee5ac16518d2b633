use super::{Force, Motion, skew, skew_squared};
use nalgebra::{Matrix3, Matrix6, Vector3};
use std::ops::{Add, AddAssign};

/// Rigid-body spatial inertia about the origin of its frame, stored as mass `m` (kg), first
/// moment `h = m c` (kg m, `c` the centre of mass) and rotational inertia about the origin
/// `io = I_c - m [c]x^2` (kg m^2).
///
/// These three are linear in the body, so composite inertias are plain sums and massless links
/// need no special case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    pub mass: f64,
    pub h: Vector3<f64>,
    pub io: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            h: Vector3::zeros(),
            io: Matrix3::zeros(),
        }
    }

    /// From mass, centre of mass `c` and rotational inertia `i_c` about the centre of mass,
    /// all in this frame.
    pub fn from_com(mass: f64, c: Vector3<f64>, i_c: &Matrix3<f64>) -> Self {
        Self {
            mass,
            h: c * mass,
            io: i_c - skew_squared(&c) * mass,
        }
    }

    /// The same body with its density multiplied by `s`: mass, first and second moments all
    /// scale by `s`, the centre of mass stays (a model-error knob for the hardware emulator).
    pub fn scale(&mut self, s: f64) {
        self.mass *= s;
        self.h *= s;
        self.io *= s;
    }

    /// Centre of mass, `None` for a massless body.
    pub fn com(&self) -> Option<Vector3<f64>> {
        (self.mass > 0.0).then(|| self.h / self.mass)
    }

    /// Rotational inertia about the centre of mass.
    pub fn inertia_at_com(&self) -> Matrix3<f64> {
        match self.com() {
            Some(c) => self.io + skew_squared(&c) * self.mass,
            None => self.io,
        }
    }

    /// Spatial momentum `I v` of a body moving with twist `v` (same frame).
    #[inline]
    pub fn apply(&self, v: &Motion) -> Force {
        Force::new(
            self.io * v.angular + self.h.cross(&v.linear),
            v.linear * self.mass - self.h.cross(&v.angular),
        )
    }

    /// Kinetic energy `1/2 v^T I v` (J).
    #[inline]
    pub fn kinetic_energy(&self, v: &Motion) -> f64 {
        0.5 * v.dot(&self.apply(v))
    }

    /// The 6x6 matrix in `[angular; linear]` order.
    #[inline]
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let hx = skew(&self.h);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.io);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        m
    }
}

impl Add for Inertia {
    type Output = Inertia;
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            io: self.io + o.io,
        }
    }
}

impl AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.io += o.io;
    }
}
