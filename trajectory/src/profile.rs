//! The minimum-jerk time scaling `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` (Flash and Hogan, 1985): rest to
//! rest, zero velocity and acceleration at both ends, so a move built on it starts and stops
//! without a jump in velocity or acceleration.

/// `s` from 0 to 1 over `[start_s, start_s + duration_s]`, 0 before, 1 after.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MinJerkProfile {
    pub start_s: f64,
    pub duration_s: f64,
}

impl MinJerkProfile {
    /// `(s, ds/dt, d²s/dt²)` at time `t` (s, 1/s, 1/s²).
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let d = self.duration_s;
        let tau = (t - self.start_s) / d;
        if tau <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if tau >= 1.0 {
            return (1.0, 0.0, 0.0);
        }
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
        let ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2) / d;
        let dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2) / (d * d);
        (s, ds, dds)
    }

    /// `∫ s dt` from the start to `t` (s): the phase of a speed ramped by this profile.
    pub fn integral(&self, t: f64) -> f64 {
        let d = self.duration_s;
        let tau = ((t - self.start_s) / d).clamp(0.0, 1.0);
        let t4 = tau * tau * tau * tau;
        let ramp = d * t4 * (2.5 - 3.0 * tau + tau * tau);
        ramp + (t - self.start_s - d).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::finite_difference::{assert_derivative, central};

    #[test]
    fn hand_values() {
        let p = MinJerkProfile {
            start_s: 1.0,
            duration_s: 2.0,
        };
        assert_eq!(p.at(0.5), (0.0, 0.0, 0.0));
        assert_eq!(p.at(3.5), (1.0, 0.0, 0.0));
        // Midpoint: s = 1/2, ds = 30/16 / 2 = 0.9375, dds = 0.
        let (s, ds, dds) = p.at(2.0);
        assert!((s - 0.5).abs() < 1e-15 && (ds - 0.9375).abs() < 1e-15 && dds.abs() < 1e-15);
        // tau = 1/4: s = 10/64 - 15/256 + 6/1024 = 0.103515625.
        let (s, _, _) = p.at(1.5);
        assert!((s - 0.103515625).abs() < 1e-15);
        // ∫ s over the whole move is d/2; after it grows like t.
        assert!((p.integral(3.0) - 1.0).abs() < 1e-15);
        assert!((p.integral(4.0) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn derivatives_are_finite_differences() {
        let p = MinJerkProfile {
            start_s: 0.2,
            duration_s: 1.3,
        };
        for i in 0..40 {
            let t = 0.1013 + i as f64 * 0.04;
            let (_, ds, dds) = p.at(t);
            assert_derivative(central(|x| p.at(x).0, t), ds, 1e-7, t);
            assert_derivative(central(|x| p.at(x).1, t), dds, 1e-6, t);
            assert_derivative(central(|x| p.integral(x), t), p.at(t).0, 1e-8, t);
        }
    }
}
