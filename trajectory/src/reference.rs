//! A target's reference: its set-point at `t = 0` moved by a trajectory, or held.

use crate::{Circle, MinJerk, Motion, Slew, Waypoints};
use nalgebra::{UnitQuaternion, Vector3, Vector6};

/// The trajectory kinds.
#[derive(Clone, Debug, PartialEq)]
pub enum Trajectory {
    MinJerk(MinJerk),
    Slew(Slew),
    Circle(Circle),
    Waypoints(Waypoints),
}

impl Trajectory {
    /// The motion relative to the set-point at time `t` (s since the run's start).
    pub fn motion(&self, t: f64) -> Motion {
        match self {
            Trajectory::MinJerk(m) => m.motion(t),
            Trajectory::Slew(s) => s.motion(t),
            Trajectory::Circle(c) => c.motion(t),
            Trajectory::Waypoints(w) => w.motion(t),
        }
    }
}

/// The reference at one time, world frame: pose, twist `[v; ω]`, acceleration `[a; α]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefSample {
    pub position: Vector3<f64>,
    pub orientation: UnitQuaternion<f64>,
    pub twist: Vector6<f64>,
    pub acceleration: Vector6<f64>,
}

/// A target's reference: `p_ref(t) = p_d(0) + Δp(t)`, `R_ref(t) = Q(t) R_d(0)` (crate docs),
/// or the set-point itself when there is no trajectory (the regulation case of the paper).
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    pub position: Vector3<f64>,
    pub orientation: UnitQuaternion<f64>,
    pub trajectory: Option<Trajectory>,
}

impl Reference {
    /// The set-point held: the paper's constant desired pose (Sec. II-A).
    pub fn constant(position: Vector3<f64>, orientation: UnitQuaternion<f64>) -> Self {
        Self {
            position,
            orientation,
            trajectory: None,
        }
    }

    /// Whether the reference moves (a trajectory is configured).
    pub fn is_moving(&self) -> bool {
        self.trajectory.is_some()
    }

    /// The pose at `t`. Without a trajectory: the set-point, exactly (bit for bit).
    pub fn pose(&self, t: f64) -> (Vector3<f64>, UnitQuaternion<f64>) {
        match &self.trajectory {
            None => (self.position, self.orientation),
            Some(tr) => {
                let m = tr.motion(t);
                (self.position + m.dp, m.rot * self.orientation)
            }
        }
    }

    /// Pose, twist and acceleration at `t`.
    pub fn sample(&self, t: f64) -> RefSample {
        let six = |l: Vector3<f64>, r: Vector3<f64>| Vector6::new(l.x, l.y, l.z, r.x, r.y, r.z);
        let (m, position, orientation) = match &self.trajectory {
            None => (Motion::rest(), self.position, self.orientation),
            Some(tr) => {
                let m = tr.motion(t);
                (m, self.position + m.dp, m.rot * self.orientation)
            }
        };
        RefSample {
            position,
            orientation,
            twist: six(m.v, m.w),
            acceleration: six(m.a, m.alpha),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MinJerkProfile;

    #[test]
    fn constant_is_the_set_point_and_a_moving_one_starts_there() {
        let p = Vector3::new(1.0, 2.0, 3.0);
        let q = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3);
        let c = Reference::constant(p, q);
        assert_eq!(c.pose(7.0), (p, q));
        assert_eq!(c.sample(7.0).twist, Vector6::zeros());
        let moving = Reference {
            trajectory: Some(Trajectory::Slew(Slew {
                profile: MinJerkProfile {
                    start_s: 0.0,
                    duration_s: 2.0,
                },
                axis: Vector3::z_axis(),
                angle: 0.4,
            })),
            ..c.clone()
        };
        let (p0, q0) = moving.pose(0.0);
        assert_eq!(p0, p);
        assert!(q0.angle_to(&q) < 1e-15);
        // World angular velocity is the slew's: R_ref = Q(t) R_d(0).
        let s = moving.sample(1.0);
        assert!((s.twist[5] - 0.4 * 1.875 / 2.0).abs() < 1e-15);
        let (_, q1) = moving.pose(1.0);
        assert!((q1 * q.inverse()).angle() - 0.2 < 1e-15);
    }
}
