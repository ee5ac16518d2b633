//! A circle in a plane, the orientation held: a fly-around or an inspection path.

use crate::{MinJerkProfile, Motion};
use nalgebra::{Unit, Vector3};

/// `Δp(θ) = c + r (cos θ u + sin θ w)` with `u = −c / |c|` (from the centre to the start
/// point), `w = n × u`, so `Δp(0) = 0`; the phase `θ(t)` turns at `ω = 2π / period`,
/// right-handed about `n`, reaching that rate through a minimum-jerk ramp of `ramp_s` (the
/// speed `r θ̇` then starts from zero): `θ̇ = ω s(t)`, `θ = ω ∫ s dt`, `θ̈ = ω ṡ`.
/// `v = r θ̇ t̂`, `a = r θ̈ t̂ − r θ̇² ê` with `ê = cos θ u + sin θ w`, `t̂ = −sin θ u + cos θ w`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// The phase's speed ramp; `duration_s = 0` means full speed from `start_s` (only valid at
    /// `start_s = 0`, checked by the configuration).
    pub ramp: MinJerkProfile,
    /// `c`: centre relative to the start point (m, world), perpendicular to `normal`.
    pub center: Vector3<f64>,
    pub normal: Unit<Vector3<f64>>,
    /// `ω` (rad/s).
    pub rate: f64,
}

impl Circle {
    /// `(θ, θ̇, θ̈)` at `t`.
    fn phase(&self, t: f64) -> (f64, f64, f64) {
        let since = t - self.ramp.start_s;
        if since <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if self.ramp.duration_s == 0.0 {
            return (self.rate * since, self.rate, 0.0);
        }
        let (s, ds, _) = self.ramp.at(t);
        (
            self.rate * self.ramp.integral(t),
            self.rate * s,
            self.rate * ds,
        )
    }

    pub fn motion(&self, t: f64) -> Motion {
        let r = self.center.norm();
        let u = -self.center / r;
        let w = self.normal.cross(&u);
        let (th, dth, ddth) = self.phase(t);
        let (s, c) = th.sin_cos();
        let e = u * c + w * s;
        let tangent = w * c - u * s;
        Motion {
            dp: self.center + e * r,
            v: tangent * (r * dth),
            a: tangent * (r * ddth) - e * (r * dth * dth),
            ..Motion::rest()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Trajectory;
    use crate::finite_difference::check_motion;

    fn circle(ramp_s: f64) -> Circle {
        Circle {
            ramp: MinJerkProfile {
                start_s: if ramp_s > 0.0 { 1.0 } else { 0.0 },
                duration_s: ramp_s,
            },
            center: Vector3::new(0.0, 0.2, 0.0),
            normal: Vector3::z_axis(),
            rate: std::f64::consts::TAU / 8.0,
        }
    }

    #[test]
    fn hand_values() {
        // Full speed from 0: a quarter turn after 2 s, at (0.2, 0.2) relative to the start
        // (u = -y, w = z × -y = +x), speed r ω = 0.2 π / 4, centripetal r ω².
        let c = circle(0.0);
        let m = c.motion(2.0);
        assert!((m.dp - Vector3::new(0.2, 0.2, 0.0)).amax() < 1e-15);
        let w = std::f64::consts::TAU / 8.0;
        assert!((m.v - Vector3::new(0.0, 0.2 * w, 0.0)).amax() < 1e-15);
        assert!((m.a - Vector3::new(-0.2 * w * w, 0.0, 0.0)).amax() < 1e-15);
        assert_eq!(c.motion(0.0).dp.amax(), 0.0);
        // With a 2 s ramp from t = 1: at rest at the start, phase ω (2/2 + 1) after 2 s more.
        let r = circle(2.0);
        assert_eq!(r.motion(1.0).v, Vector3::zeros());
        let (th, dth, _) = r.phase(4.0);
        assert!((th - w * 2.0).abs() < 1e-15 && (dth - w).abs() < 1e-15);
    }

    #[test]
    fn derivatives_are_finite_differences() {
        for ramp in [0.0, 2.0] {
            let t = Trajectory::Circle(circle(ramp));
            check_motion(&t, (0..40).map(|i| 0.07 + i as f64 * 0.25));
        }
    }
}
