//! A slew: rotation by `angle` about a fixed world axis on a minimum-jerk time scaling, no
//! translation (a satellite re-pointing while it keeps station).

use crate::{MinJerkProfile, Motion};
use nalgebra::{Unit, UnitQuaternion, Vector3};

/// `Q(t) = exp([s(t) θ n]×)`, `ω = ṡ θ n`, `α = s̈ θ n` (`n` unit, world).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slew {
    pub profile: MinJerkProfile,
    pub axis: Unit<Vector3<f64>>,
    /// `θ` (rad), signed: positive turns right-handed about `axis`.
    pub angle: f64,
}

impl Slew {
    pub fn motion(&self, t: f64) -> Motion {
        let phi = self.axis.into_inner() * self.angle;
        let (rot, w, alpha) =
            Motion::about_fixed_axis(UnitQuaternion::identity(), &phi, self.profile.at(t));
        Motion {
            rot,
            w,
            alpha,
            ..Motion::rest()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Trajectory;
    use crate::finite_difference::check_motion;

    fn slew() -> Slew {
        Slew {
            profile: MinJerkProfile {
                start_s: 1.0,
                duration_s: 20.0,
            },
            axis: Unit::new_normalize(Vector3::new(0.0, 0.0, 2.0)),
            angle: 10f64.to_radians(),
        }
    }

    #[test]
    fn hand_values() {
        let s = slew();
        let mid = s.motion(11.0);
        // Half the angle about z; peak rate 1.875 θ / T = 0.0163625 rad/s.
        assert!((mid.rot.angle() - 5f64.to_radians()).abs() < 1e-15);
        assert!((mid.w.z - 1.875 * 10f64.to_radians() / 20.0).abs() < 1e-15);
        assert_eq!((mid.w.x, mid.w.y, mid.dp), (0.0, 0.0, Vector3::zeros()));
        assert_eq!(s.motion(0.5).rot, UnitQuaternion::identity());
        assert!((s.motion(30.0).rot.angle() - 10f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn derivatives_are_finite_differences() {
        check_motion(
            &Trajectory::Slew(slew()),
            (0..50).map(|i| 0.3 + i as f64 * 0.5),
        );
    }
}
