//! A motion relative to a set-point: what every trajectory kind returns at a time.

use nalgebra::{UnitQuaternion, Vector3};

/// Displacement from the set-point at `t = 0` and its derivatives, world frame (module docs of
/// the crate): `p_ref = p_d(0) + dp`, `R_ref = rot R_d(0)`; `v`, `a` (m/s, m/s²) derivatives of
/// `dp`; `w`, `alpha` (rad/s, rad/s²) the world angular velocity of `rot` and its derivative
/// (also those of `R_ref`, since `R_d(0)` is constant).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    pub dp: Vector3<f64>,
    pub v: Vector3<f64>,
    pub a: Vector3<f64>,
    pub rot: UnitQuaternion<f64>,
    pub w: Vector3<f64>,
    pub alpha: Vector3<f64>,
}

impl Motion {
    /// No displacement, at rest.
    pub fn rest() -> Self {
        Self {
            dp: Vector3::zeros(),
            v: Vector3::zeros(),
            a: Vector3::zeros(),
            rot: UnitQuaternion::identity(),
            w: Vector3::zeros(),
            alpha: Vector3::zeros(),
        }
    }

    /// A rotation `exp([s φ]×) base` about the fixed world axis of `φ` with the scalar profile
    /// `(s, ṡ, s̈)`: `ω = ṡ φ`, `α = s̈ φ` (the axis does not move, so no `ω × ...` term).
    pub fn about_fixed_axis(
        base: UnitQuaternion<f64>,
        phi: &Vector3<f64>,
        (s, ds, dds): (f64, f64, f64),
    ) -> (UnitQuaternion<f64>, Vector3<f64>, Vector3<f64>) {
        (
            UnitQuaternion::from_scaled_axis(phi * s) * base,
            phi * ds,
            phi * dds,
        )
    }
}
