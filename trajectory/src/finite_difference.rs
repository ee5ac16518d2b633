//! Test helpers: central differences of a reference, to check its velocity and acceleration.

use crate::{Motion, Trajectory};
use nalgebra::Vector3;

/// Step of the central differences (s): small enough for the O(h²) error, large enough for
/// round-off at the amplitudes used (0.1 to 1).
pub const H: f64 = 1e-5;

pub fn central(f: impl Fn(f64) -> f64, t: f64) -> f64 {
    (f(t + H) - f(t - H)) / (2.0 * H)
}

pub fn assert_derivative(numeric: f64, analytic: f64, tol: f64, t: f64) {
    assert!(
        (numeric - analytic).abs() <= tol,
        "t = {t}: finite difference {numeric} vs analytic {analytic}"
    );
}

/// World angular velocity from two orientations `h` apart: `log(R(t+h) R(t−h)ᵀ) / 2h`.
fn omega_fd(m: impl Fn(f64) -> Motion, t: f64) -> Vector3<f64> {
    (m(t + H).rot * m(t - H).rot.inverse()).scaled_axis() / (2.0 * H)
}

/// Checks `p -> v -> a` and `R -> ω -> α` of `traj` by central differences at `times`.
pub fn check_motion(traj: &Trajectory, times: impl IntoIterator<Item = f64>) {
    let m = |t: f64| traj.motion(t);
    for t in times {
        let now = m(t);
        let v = (m(t + H).dp - m(t - H).dp) / (2.0 * H);
        let a = (m(t + H).v - m(t - H).v) / (2.0 * H);
        let w = omega_fd(m, t);
        let alpha = (m(t + H).w - m(t - H).w) / (2.0 * H);
        for (name, num, ana, tol) in [
            ("v", v, now.v, 1e-7),
            ("a", a, now.a, 1e-6),
            ("w", w, now.w, 1e-7),
            ("alpha", alpha, now.alpha, 1e-6),
        ] {
            assert!(
                (num - ana).amax() <= tol,
                "t = {t}: {name} finite difference {num:?} vs analytic {ana:?}"
            );
        }
    }
}
