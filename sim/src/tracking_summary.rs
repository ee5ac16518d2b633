//! Tracking errors for `summary.json`: RMS and peak of the end effector's and the base's pose
//! errors against their references (which are the set-points when they do not move), after
//! the first second, so that the start (when a reference may set off at speed) is not judged.

use crate::PoseErrors;
use serde::Serialize;

/// Errors before this time are not counted (s).
pub const TRACKING_FROM_S: f64 = 1.0;

/// RMS and peak of one target's error norms (m, rad) over `t ≥ 1 s`; `null` when the run did
/// not reach `t = 1 s`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TrackingErrors {
    pub rms_pos_m: Option<f64>,
    pub peak_pos_m: Option<f64>,
    pub rms_rot_rad: Option<f64>,
    pub peak_rot_rad: Option<f64>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TrackingSummary {
    /// From this time on (s).
    pub from_s: f64,
    pub ee: TrackingErrors,
    pub base: TrackingErrors,
}

/// Running sums of one target's errors.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct TrackingAcc {
    n: u64,
    pos2: f64,
    rot2: f64,
    peak_pos: f64,
    peak_rot: f64,
}

impl TrackingAcc {
    pub fn add(&mut self, t_s: f64, e: &PoseErrors) {
        if t_s < TRACKING_FROM_S {
            return;
        }
        let (p, r) = (e.pos.norm(), e.angle);
        self.n += 1;
        self.pos2 += p * p;
        self.rot2 += r * r;
        // max() would drop a NaN; a non-finite error must show.
        if p > self.peak_pos || p.is_nan() {
            self.peak_pos = p;
        }
        if r > self.peak_rot || r.is_nan() {
            self.peak_rot = r;
        }
    }

    pub fn finish(&self) -> TrackingErrors {
        if self.n == 0 {
            return TrackingErrors::default();
        }
        let n = self.n as f64;
        TrackingErrors {
            rms_pos_m: Some((self.pos2 / n).sqrt()),
            peak_pos_m: Some(self.peak_pos),
            rms_rot_rad: Some((self.rot2 / n).sqrt()),
            peak_rot_rad: Some(self.peak_rot),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn rms_and_peak_after_the_first_second() {
        let mut a = TrackingAcc::default();
        assert_eq!(a.finish(), TrackingErrors::default());
        let e = |p: f64, r: f64| PoseErrors {
            pos: Vector3::new(p, 0.0, 0.0),
            ypr: [0.0; 3],
            angle: r,
        };
        a.add(0.5, &e(100.0, 100.0)); // before 1 s: not counted
        a.add(1.0, &e(3.0, 0.1));
        a.add(2.0, &e(-4.0, 0.2));
        let f = a.finish();
        assert_eq!(f.peak_pos_m, Some(4.0));
        assert_eq!(f.peak_rot_rad, Some(0.2));
        assert!((f.rms_pos_m.unwrap() - 12.5f64.sqrt()).abs() < 1e-15);
        assert!((f.rms_rot_rad.unwrap() - 0.025f64.sqrt()).abs() < 1e-15);
    }
}
