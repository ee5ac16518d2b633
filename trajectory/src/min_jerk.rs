//! A point-to-point move: translation by `displacement` and rotation by the world rotation
//! vector `rotation`, both on one minimum-jerk time scaling.

use crate::{MinJerkProfile, Motion};
use nalgebra::{UnitQuaternion, Vector3};

/// `Δp(t) = s(t) d`, `Q(t) = exp([s(t) φ]×)`: straight line and a rotation about the fixed
/// world axis of `φ`, so `v = ṡ d`, `a = s̈ d`, `ω = ṡ φ`, `α = s̈ φ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MinJerk {
    pub profile: MinJerkProfile,
    /// `d` (m, world).
    pub displacement: Vector3<f64>,
    /// `φ` (rad, world rotation vector).
    pub rotation: Vector3<f64>,
}

impl MinJerk {
    pub fn motion(&self, t: f64) -> Motion {
        let (s, ds, dds) = self.profile.at(t);
        let (rot, w, alpha) =
            Motion::about_fixed_axis(UnitQuaternion::identity(), &self.rotation, (s, ds, dds));
        Motion {
            dp: self.displacement * s,
            v: self.displacement * ds,
            a: self.displacement * dds,
            rot,
            w,
            alpha,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Trajectory;
    use crate::finite_difference::check_motion;

    fn mj() -> MinJerk {
        MinJerk {
            profile: MinJerkProfile {
                start_s: 0.0,
                duration_s: 10.0,
            },
            displacement: Vector3::new(0.3, 0.0, -0.1),
            rotation: Vector3::new(0.0, 0.2, 0.1),
        }
    }

    #[test]
    fn hand_values() {
        let m = mj().motion(5.0);
        // Midpoint: half the displacement, peak speed 1.875 d / T.
        assert!((m.dp - Vector3::new(0.15, 0.0, -0.05)).amax() < 1e-15);
        assert!((m.v - Vector3::new(0.05625, 0.0, -0.01875)).amax() < 1e-15);
        assert!(m.a.amax() < 1e-15);
        let half = UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.1, 0.05));
        assert!(m.rot.angle_to(&half) < 1e-15);
        let end = mj().motion(12.0);
        assert_eq!((end.v, end.w), (Vector3::zeros(), Vector3::zeros()));
        assert!((end.dp - mj().displacement).amax() < 1e-15);
    }

    #[test]
    fn derivatives_are_finite_differences() {
        let t = Trajectory::MinJerk(mj());
        check_motion(&t, (0..60).map(|i| 0.05 + i as f64 * 0.2));
    }
}
