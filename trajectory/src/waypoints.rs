//! A list of timed waypoints, joined by quintic segments: position by Hermite interpolation of
//! the waypoints' positions and velocities (acceleration zero at every waypoint), orientation
//! by a rest-to-rest minimum-jerk rotation on SO(3) between consecutive waypoints.

use crate::{MinJerkProfile, Motion};
use nalgebra::{UnitQuaternion, Vector3};

/// One waypoint: time (s), displacement from the set-point (m, world), velocity (m/s, world),
/// rotation from the set-point's orientation (world, `R = Q R_d(0)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knot {
    pub t: f64,
    pub p: Vector3<f64>,
    pub v: Vector3<f64>,
    pub q: UnitQuaternion<f64>,
}

/// Segments between `knots[i]` and `knots[i + 1]`; `knots[0]` is the set-point at `t = 0`,
/// at rest. Over a segment of length `T`, `τ = (t − t_i)/T`:
/// `Δp = H₀ p_i + T H₁ v_i + T H₄ v_{i+1} + H₅ p_{i+1}` with the quintic Hermite basis
/// `H₀ = 1 − 10τ³ + 15τ⁴ − 6τ⁵`, `H₁ = τ − 6τ³ + 8τ⁴ − 3τ⁵`, `H₄ = −4τ³ + 7τ⁴ − 3τ⁵`,
/// `H₅ = 10τ³ − 15τ⁴ + 6τ⁵` (position and velocity match at both ends, acceleration is zero
/// there), so velocity and acceleration are continuous. `Q = exp([s(τ) φ_i]×) Q_i`,
/// `φ_i = log(Q_{i+1} Q_iᵀ)`, `s` the minimum-jerk scaling: `ω = ṡ φ_i`, zero at every
/// waypoint. After the last waypoint (whose velocity must be zero) the pose is held.
#[derive(Clone, Debug, PartialEq)]
pub struct Waypoints {
    knots: Vec<Knot>,
    /// `φ_i` per segment.
    phis: Vec<Vector3<f64>>,
}

/// Hermite basis and its first and second derivatives in `τ`: `[H₀, H₁, H₄, H₅]`.
fn basis(tau: f64) -> [[f64; 4]; 3] {
    let (t2, t3, t4, t5) = (tau * tau, tau.powi(3), tau.powi(4), tau.powi(5));
    [
        [
            1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
            tau - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
            -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
            10.0 * t3 - 15.0 * t4 + 6.0 * t5,
        ],
        [
            -30.0 * t2 + 60.0 * t3 - 30.0 * t4,
            1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4,
            -12.0 * t2 + 28.0 * t3 - 15.0 * t4,
            30.0 * t2 - 60.0 * t3 + 30.0 * t4,
        ],
        [
            -60.0 * tau + 180.0 * t2 - 120.0 * t3,
            -36.0 * tau + 96.0 * t2 - 60.0 * t3,
            -24.0 * tau + 84.0 * t2 - 60.0 * t3,
            60.0 * tau - 180.0 * t2 + 120.0 * t3,
        ],
    ]
}

impl Waypoints {
    /// `knots` after the implicit start (times increasing from above 0, last velocity zero):
    /// the configuration checks these (`crate::WaypointsConfig`).
    pub(crate) fn new(after_start: Vec<Knot>) -> Self {
        let start = Knot {
            t: 0.0,
            p: Vector3::zeros(),
            v: Vector3::zeros(),
            q: UnitQuaternion::identity(),
        };
        let knots: Vec<Knot> = std::iter::once(start).chain(after_start).collect();
        let phis = knots
            .windows(2)
            .map(|w| (w[1].q * w[0].q.inverse()).scaled_axis())
            .collect();
        Self { knots, phis }
    }

    /// The waypoints, the implicit start first.
    pub fn knots(&self) -> &[Knot] {
        &self.knots
    }

    pub fn motion(&self, t: f64) -> Motion {
        let last = self.knots[self.knots.len() - 1];
        if t >= last.t {
            return Motion {
                dp: last.p,
                rot: last.q,
                ..Motion::rest()
            };
        }
        if t <= 0.0 {
            return Motion::rest();
        }
        // Segment i: t_i <= t < t_{i+1} (few waypoints: a linear search is fine).
        let i = self.knots.windows(2).position(|w| t < w[1].t).unwrap_or(0);
        let (k0, k1) = (self.knots[i], self.knots[i + 1]);
        let d = k1.t - k0.t;
        let [h, dh, ddh] = basis((t - k0.t) / d);
        let comb = |b: &[f64; 4]| k0.p * b[0] + k0.v * (d * b[1]) + k1.v * (d * b[2]) + k1.p * b[3];
        let profile = MinJerkProfile {
            start_s: k0.t,
            duration_s: d,
        };
        let (rot, w, alpha) = Motion::about_fixed_axis(k0.q, &self.phis[i], profile.at(t));
        Motion {
            dp: comb(&h),
            v: comb(&dh) / d,
            a: comb(&ddh) / (d * d),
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

    fn path() -> Waypoints {
        Waypoints::new(vec![
            Knot {
                t: 2.0,
                p: Vector3::new(0.1, 0.0, 0.0),
                v: Vector3::new(0.05, 0.02, 0.0),
                q: UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, 0.2)),
            },
            Knot {
                t: 5.0,
                p: Vector3::new(0.2, 0.1, -0.05),
                v: Vector3::zeros(),
                q: UnitQuaternion::from_scaled_axis(Vector3::new(0.1, 0.0, 0.2)),
            },
        ])
    }

    #[test]
    fn hand_values() {
        let w = path();
        // At the waypoints: their positions, velocities and orientations exactly.
        let m = w.motion(2.0);
        assert!((m.dp - Vector3::new(0.1, 0.0, 0.0)).amax() < 1e-15);
        assert!((m.v - Vector3::new(0.05, 0.02, 0.0)).amax() < 1e-15);
        assert!(m.a.amax() < 1e-15 && m.w.amax() < 1e-15);
        // Midway along the first segment (τ = 1/2, T = 2): H = [1/2, 5/32, -5/32, 1/2], so
        // Δp.x = 0.05 - 2 * 5/32 * 0.05 = 0.034375; the rotation is half of 0.2 rad about z.
        let m = w.motion(1.0);
        assert!((m.dp.x - 0.034375).abs() < 1e-15, "{}", m.dp.x);
        assert!((m.dp.y + 2.0 * 5.0 / 32.0 * 0.02).abs() < 1e-15);
        assert!((m.rot.angle() - 0.1).abs() < 1e-15);
        let end = w.motion(9.0);
        assert_eq!(end.v, Vector3::zeros());
        assert!((end.dp - Vector3::new(0.2, 0.1, -0.05)).amax() < 1e-15);
    }

    #[test]
    fn derivatives_are_finite_differences() {
        let t = Trajectory::Waypoints(path());
        check_motion(&t, (0..30).map(|i| 0.05 + i as f64 * 0.2));
    }
}
