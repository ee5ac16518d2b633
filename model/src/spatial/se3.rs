use super::{Force, Inertia, Motion, skew};
use nalgebra::{Matrix3, Matrix6, Rotation3, UnitQuaternion, Vector3};
use std::ops::Mul;

/// A rigid transform: the pose of a child frame `C` in a parent frame `P`.
///
/// `rotation` maps `C` coordinates to `P` coordinates and `translation` is the origin of `C` in
/// `P` coordinates, so a point maps as `x_P = rotation * x_C + translation`. `act_*` maps
/// spatial quantities from `C` to `P` coordinates; `inv_act_*` from `P` to `C`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    pub const fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// URDF `<origin xyz rpy>`: fixed-axis roll about x, then pitch about y, then yaw about z.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Self::new(*r.matrix(), Vector3::from(xyz))
    }

    pub fn from_quaternion(q: &UnitQuaternion<f64>, translation: Vector3<f64>) -> Self {
        Self::new(*q.to_rotation_matrix().matrix(), translation)
    }

    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rotation.transpose();
        Se3::new(rt, -(rt * self.translation))
    }

    #[inline]
    pub fn transform_point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * x + self.translation
    }

    /// Twist in `C` coordinates to `P` coordinates (origin moved from `C`'s to `P`'s).
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let w = self.rotation * m.angular;
        Motion::new(w, self.rotation * m.linear + self.translation.cross(&w))
    }

    /// Twist in `P` coordinates to `C` coordinates.
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion) -> Motion {
        let lin = m.linear - self.translation.cross(&m.angular);
        Motion::new(self.rotation.tr_mul(&m.angular), self.rotation.tr_mul(&lin))
    }

    /// Wrench in `C` coordinates to `P` coordinates (moment taken about `P`'s origin).
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rotation * f.linear;
        Force::new(
            self.rotation * f.angular + self.translation.cross(&lin),
            lin,
        )
    }

    /// Wrench in `P` coordinates to `C` coordinates.
    #[inline]
    pub fn inv_act_force(&self, f: &Force) -> Force {
        let ang = f.angular - self.translation.cross(&f.linear);
        Force::new(self.rotation.tr_mul(&ang), self.rotation.tr_mul(&f.linear))
    }

    /// Rigid-body inertia given in `C` to `P` (linear in mass, first moment and rotational
    /// inertia, so it is exact for massless bodies too).
    ///
    /// `I_P = R I_C R^T + m (|p|^2 1 - p p^T) + 2 (h.p) 1 - h p^T - p h^T` with `h = R h_C`:
    /// the parallel-axis theorem expanded so that no division by the mass is needed. Written
    /// out on the six independent entries: this is the inner loop of CRBA.
    #[inline]
    pub fn act_inertia(&self, i: &Inertia) -> Inertia {
        let mut out = Inertia::zero();
        self.act_inertia_into(i, &mut out);
        out
    }

    /// [`Se3::act_inertia`] written in place: in CRBA's inner loop, returning the 13 numbers by
    /// value and copying them into the workspace costs more than computing them (the copy's wide
    /// loads stall on the narrow stores that built the value).
    #[inline]
    pub fn act_inertia_into(&self, i: &Inertia, out: &mut Inertia) {
        let r = &self.rotation;
        let p = &self.translation;
        let h = r * i.h;
        let m = i.mass;
        // M = R * io, then only the upper triangle of M R^T.
        let rm = r * i.io;
        let sym = |a: usize, b: usize| {
            rm[(a, 0)] * r[(b, 0)] + rm[(a, 1)] * r[(b, 1)] + rm[(a, 2)] * r[(b, 2)]
        };
        let hp2 = 2.0 * h.dot(p);
        let pp = p.norm_squared();
        let diag = |a: usize| sym(a, a) + m * (pp - p[a] * p[a]) + hp2 - 2.0 * h[a] * p[a];
        let off = |a: usize, b: usize| sym(a, b) - m * p[a] * p[b] - h[a] * p[b] - p[a] * h[b];
        let (xx, yy, zz) = (diag(0), diag(1), diag(2));
        let (xy, xz, yz) = (off(0, 1), off(0, 2), off(1, 2));
        out.mass = m;
        for k in 0..3 {
            out.h[k] = h[k] + p[k] * m;
        }
        let io = &mut out.io;
        io[(0, 0)] = xx;
        io[(1, 1)] = yy;
        io[(2, 2)] = zz;
        io[(0, 1)] = xy;
        io[(1, 0)] = xy;
        io[(0, 2)] = xz;
        io[(2, 0)] = xz;
        io[(1, 2)] = yz;
        io[(2, 1)] = yz;
    }

    /// Articulated-body inertia (`[angular; linear]` 6x6, in `C`) to `P`: `X^T I X` with `X` the
    /// motion transform `P -> C`, done by 3x3 blocks (about 3x cheaper than two 6x6 products).
    #[inline]
    pub fn act_matrix6(&self, ia: &Matrix6<f64>) -> Matrix6<f64> {
        let r = &self.rotation;
        let a = ia.fixed_view::<3, 3>(0, 0);
        let b = ia.fixed_view::<3, 3>(0, 3);
        let c = ia.fixed_view::<3, 3>(3, 3);
        let a1 = r * a * r.transpose();
        let b1 = r * b * r.transpose();
        let c1 = r * c * r.transpose();
        let px = skew(&self.translation);
        let b1p = b1 * px;
        let c1p = c1 * px;
        let tl = a1 - b1p - b1p.transpose() - px * c1p;
        let tr = b1 + px * c1;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&tl);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&tr);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&tr.transpose());
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&c1);
        out
    }

    /// The 6x6 motion transform `C -> P` in `[angular; linear]` order (tests and debugging).
    pub fn to_motion_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(skew(&self.translation) * self.rotation));
        x
    }
}

impl Mul for Se3 {
    type Output = Se3;
    /// `a * b`: the pose of `b`'s child in `a`'s parent.
    #[inline]
    fn mul(self, b: Se3) -> Se3 {
        Se3::new(
            self.rotation * b.rotation,
            self.rotation * b.translation + self.translation,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector6;

    fn sample() -> Se3 {
        Se3::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -0.9, 1.3])
    }

    #[test]
    fn motion_and_force_transforms_match_matrices_and_keep_power() {
        let x = sample();
        let m = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let f = Force::new(Vector3::new(-0.4, 0.8, 0.2), Vector3::new(3.0, 1.0, -2.0));
        let xm = x.to_motion_matrix();
        assert!((x.act_motion(&m).to_vector() - xm * m.to_vector()).norm() < 1e-14);
        // The force transform is the inverse transpose of the motion transform.
        let xf = xm.try_inverse().expect("invertible").transpose();
        assert!((x.act_force(&f).to_vector() - xf * f.to_vector()).norm() < 1e-13);
        assert!((x.inv_act_motion(&x.act_motion(&m)).to_vector() - m.to_vector()).norm() < 1e-14);
        assert!((x.inv_act_force(&x.act_force(&f)).to_vector() - f.to_vector()).norm() < 1e-14);
        // Power is frame-independent.
        assert!((x.act_motion(&m).dot(&x.act_force(&f)) - m.dot(&f)).abs() < 1e-13);
    }

    #[test]
    fn inertia_transforms_agree_with_matrix_form() {
        let x = sample();
        let i = Inertia::from_com(
            2.5,
            Vector3::new(0.01, -0.02, 0.1),
            &Matrix3::new(0.02, 0.001, 0.0, 0.001, 0.03, -0.002, 0.0, -0.002, 0.01),
        );
        let xm = x.to_motion_matrix().try_inverse().expect("invertible"); // P -> C
        let expected = xm.transpose() * i.to_matrix() * xm;
        assert!((x.act_inertia(&i).to_matrix() - expected).norm() < 1e-13);
        assert!((x.act_matrix6(&i.to_matrix()) - expected).norm() < 1e-13);
        let v = Vector6::new(0.1, -0.3, 0.2, 0.5, 0.4, -0.6);
        let m = Motion::from_vector(&v);
        assert!((i.apply(&m).to_vector() - i.to_matrix() * v).norm() < 1e-14);
    }
}
