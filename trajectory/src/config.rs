//! The trajectory tables of a scenario file (`[tracking.ee]`, `[tracking.base]`), and their
//! checks: a refused trajectory names its key.

use crate::error::{require_finite, require_time};
use crate::waypoints::Knot;
use crate::{Circle, MinJerk, MinJerkProfile, Slew, Trajectory, TrajectoryError, Waypoints};
use nalgebra::{Quaternion, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// How far from 1 a quaternion's norm may be (written to 9 or more digits).
pub const UNIT_TOLERANCE: f64 = 1e-9;

/// One target's trajectory, `kind = "min_jerk" | "slew" | "circle" | "waypoints"`. Every
/// displacement, axis and rotation is in world axes, relative to the target's set-point at
/// `t = 0` (crate docs).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TrajectoryConfig {
    MinJerk(MinJerkConfig),
    Slew(SlewConfig),
    Circle(CircleConfig),
    Waypoints(WaypointsConfig),
}

/// `kind = "min_jerk"`: point to point, rest to rest.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MinJerkConfig {
    #[serde(default)]
    pub start_s: f64,
    pub duration_s: f64,
    /// Translation (m, world).
    #[serde(default)]
    pub displacement_m: [f64; 3],
    /// Rotation (world rotation vector, rad; below π).
    #[serde(default)]
    pub rotation_rad: [f64; 3],
}

/// `kind = "slew"`: rotation about a fixed world axis, rest to rest.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SlewConfig {
    #[serde(default)]
    pub start_s: f64,
    pub duration_s: f64,
    /// Axis (world, any non-zero length).
    pub axis: [f64; 3],
    pub angle_rad: f64,
}

/// `kind = "circle"`: a circle through the start point, orientation held.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CircleConfig {
    #[serde(default)]
    pub start_s: f64,
    /// Time to reach full speed from rest (minimum-jerk ramp of the phase rate). 0 starts at
    /// full speed, allowed only at `start_s = 0` (else the velocity would jump at `start_s`).
    #[serde(default)]
    pub ramp_s: f64,
    /// Centre relative to the start point (m, world), perpendicular to `normal`.
    pub center_m: [f64; 3],
    /// Plane normal (world); the circle turns right-handed about it.
    pub normal: [f64; 3],
    /// One turn at full speed (s).
    pub period_s: f64,
}

/// `kind = "waypoints"`: timed waypoints after the set-point (which is the implicit first one,
/// at `t = 0` and at rest).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaypointsConfig {
    pub waypoints: Vec<WaypointConfig>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaypointConfig {
    /// Time (s), strictly increasing, the first above 0.
    pub t_s: f64,
    /// Displacement from the set-point (m, world).
    pub position_m: [f64; 3],
    /// Velocity there (m/s, world); the last waypoint's must be zero (the pose is held after).
    #[serde(default)]
    pub velocity_mps: [f64; 3],
    /// Rotation from the set-point's orientation, `[w, x, y, z]`, unit norm (world,
    /// `R = Q R_d(0)`).
    #[serde(default = "identity_wxyz")]
    pub quaternion_wxyz: [f64; 4],
}

fn identity_wxyz() -> [f64; 4] {
    [1.0, 0.0, 0.0, 0.0]
}

/// The profile `start_s`, `duration_s`, checked.
fn profile(start_s: f64, duration_s: f64) -> Result<MinJerkProfile, TrajectoryError> {
    require_time("start_s", start_s, false)?;
    require_time("duration_s", duration_s, true)?;
    Ok(MinJerkProfile {
        start_s,
        duration_s,
    })
}

/// A non-zero finite axis, normalized.
fn axis(key: &str, v: &[f64; 3]) -> Result<Unit<Vector3<f64>>, TrajectoryError> {
    require_finite(key, v)?;
    Unit::try_new(Vector3::from(*v), 1e-12)
        .ok_or_else(|| TrajectoryError::new(key, "must be a non-zero vector"))
}

/// A rotation vector below π (its exponential is then the unique shortest rotation).
fn rotation_vector(key: &str, v: &[f64; 3]) -> Result<Vector3<f64>, TrajectoryError> {
    require_finite(key, v)?;
    let r = Vector3::from(*v);
    if r.norm() >= std::f64::consts::PI {
        return Err(TrajectoryError::new(
            key,
            format!("a rotation of {} rad: must be below pi", r.norm()),
        ));
    }
    Ok(r)
}

impl TrajectoryConfig {
    /// The trajectory, or the first refused key (relative to this table).
    pub fn build(&self) -> Result<Trajectory, TrajectoryError> {
        match self {
            TrajectoryConfig::MinJerk(c) => {
                require_finite("displacement_m", &c.displacement_m)?;
                Ok(Trajectory::MinJerk(MinJerk {
                    profile: profile(c.start_s, c.duration_s)?,
                    displacement: Vector3::from(c.displacement_m),
                    rotation: rotation_vector("rotation_rad", &c.rotation_rad)?,
                }))
            }
            TrajectoryConfig::Slew(c) => {
                let profile = profile(c.start_s, c.duration_s)?;
                let axis = axis("axis", &c.axis)?;
                rotation_vector("angle_rad", &[c.angle_rad, 0.0, 0.0])?;
                Ok(Trajectory::Slew(Slew {
                    profile,
                    axis,
                    angle: c.angle_rad,
                }))
            }
            TrajectoryConfig::Circle(c) => c.build().map(Trajectory::Circle),
            TrajectoryConfig::Waypoints(c) => c.build().map(Trajectory::Waypoints),
        }
    }
}

impl CircleConfig {
    fn build(&self) -> Result<Circle, TrajectoryError> {
        require_time("start_s", self.start_s, false)?;
        require_time("ramp_s", self.ramp_s, false)?;
        require_time("period_s", self.period_s, true)?;
        if self.ramp_s == 0.0 && self.start_s > 0.0 {
            return Err(TrajectoryError::new(
                "ramp_s",
                "0 with start_s > 0 makes the velocity jump from rest to full speed at start_s \
                 (discontinuous velocity): give a ramp, or start at 0",
            ));
        }
        let normal = axis("normal", &self.normal)?;
        require_finite("center_m", &self.center_m)?;
        let center = Vector3::from(self.center_m);
        if center.norm() == 0.0 {
            return Err(TrajectoryError::new(
                "center_m",
                "must not be zero (radius 0)",
            ));
        }
        if normal.dot(&center).abs() > 1e-9 * center.norm() {
            return Err(TrajectoryError::new(
                "center_m",
                "must be perpendicular to `normal` (the start point lies on the circle)",
            ));
        }
        Ok(Circle {
            ramp: MinJerkProfile {
                start_s: self.start_s,
                duration_s: self.ramp_s,
            },
            center,
            normal,
            rate: std::f64::consts::TAU / self.period_s,
        })
    }
}

impl WaypointsConfig {
    fn build(&self) -> Result<Waypoints, TrajectoryError> {
        if self.waypoints.is_empty() {
            return Err(TrajectoryError::new(
                "waypoints",
                "needs at least one waypoint",
            ));
        }
        let mut knots = Vec::with_capacity(self.waypoints.len());
        let (mut t_prev, mut q_prev) = (0.0, UnitQuaternion::identity());
        for (i, w) in self.waypoints.iter().enumerate() {
            let key = |k: &str| format!("waypoints[{i}].{k}");
            if !w.t_s.is_finite() || w.t_s <= t_prev {
                return Err(TrajectoryError::new(
                    key("t_s"),
                    format!(
                        "{} is out of order: times must increase strictly, after {t_prev} s \
                         (the set-point is the waypoint at 0 s)",
                        w.t_s
                    ),
                ));
            }
            require_finite(&key("position_m"), &w.position_m)?;
            require_finite(&key("velocity_mps"), &w.velocity_mps)?;
            require_finite(&key("quaternion_wxyz"), &w.quaternion_wxyz)?;
            let [qw, qx, qy, qz] = w.quaternion_wxyz;
            let raw = Quaternion::new(qw, qx, qy, qz);
            if (raw.norm() - 1.0).abs() > UNIT_TOLERANCE {
                return Err(TrajectoryError::new(
                    key("quaternion_wxyz"),
                    format!("not a unit quaternion: norm {}", raw.norm()),
                ));
            }
            let q = UnitQuaternion::new_unchecked(raw);
            if (q * q_prev.inverse()).angle() >= std::f64::consts::PI - 1e-6 {
                return Err(TrajectoryError::new(
                    key("quaternion_wxyz"),
                    "turns by pi or more from the previous waypoint: the shortest rotation is \
                     not unique; add a waypoint in between",
                ));
            }
            knots.push(Knot {
                t: w.t_s,
                p: Vector3::from(w.position_m),
                v: Vector3::from(w.velocity_mps),
                q,
            });
            (t_prev, q_prev) = (w.t_s, q);
        }
        let last = self.waypoints.len() - 1;
        if self.waypoints[last].velocity_mps != [0.0; 3] {
            return Err(TrajectoryError::new(
                format!("waypoints[{last}].velocity_mps"),
                "must be zero: the reference holds the last waypoint at rest, so a velocity \
                 there would be discontinuous",
            ));
        }
        Ok(Waypoints::new(knots))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Trajectory, String> {
        let c: TrajectoryConfig = toml::from_str(text).map_err(|e| e.to_string())?;
        c.build().map_err(|e| e.to_string())
    }

    #[test]
    fn every_kind_parses() {
        for text in [
            "kind = 'min_jerk'\nduration_s = 10\ndisplacement_m = [0.3, 0, 0]",
            "kind = 'slew'\nduration_s = 20\naxis = [0, 0, 1]\nangle_rad = 0.17",
            "kind = 'circle'\nramp_s = 2\nstart_s = 1\ncenter_m = [0, 0.1, 0]\nnormal = [0, 0, 1]\nperiod_s = 10",
            "kind = 'waypoints'\n[[waypoints]]\nt_s = 2\nposition_m = [0.1, 0, 0]\nquaternion_wxyz = [0.9950041652780258, 0, 0, 0.09983341664682815]",
        ] {
            parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        }
    }

    #[test]
    fn bad_trajectories_are_refused_with_their_key() {
        let cases = [
            // Times out of order.
            (
                "kind = 'waypoints'\n[[waypoints]]\nt_s = 2\nposition_m = [0,0,0]\n[[waypoints]]\nt_s = 1\nposition_m = [0,0,0]",
                "waypoints[1].t_s",
                "out of order",
            ),
            (
                "kind = 'waypoints'\n[[waypoints]]\nt_s = 0\nposition_m = [0,0,0]",
                "waypoints[0].t_s",
                "out of order",
            ),
            // Non-unit quaternion.
            (
                "kind = 'waypoints'\n[[waypoints]]\nt_s = 1\nposition_m = [0,0,0]\nquaternion_wxyz = [1, 0, 0, 0.1]",
                "waypoints[0].quaternion_wxyz",
                "unit quaternion",
            ),
            // Discontinuous velocity.
            (
                "kind = 'waypoints'\n[[waypoints]]\nt_s = 1\nposition_m = [0,0,0]\nvelocity_mps = [0.1,0,0]",
                "waypoints[0].velocity_mps",
                "discontinuous",
            ),
            (
                "kind = 'circle'\nstart_s = 1\ncenter_m = [0, 0.1, 0]\nnormal = [0, 0, 1]\nperiod_s = 10",
                "ramp_s",
                "discontinuous velocity",
            ),
            (
                "kind = 'circle'\ncenter_m = [0, 0.1, 0.1]\nnormal = [0, 0, 1]\nperiod_s = 10",
                "center_m",
                "perpendicular",
            ),
            (
                "kind = 'min_jerk'\nduration_s = 0",
                "duration_s",
                "positive",
            ),
            (
                "kind = 'min_jerk'\nduration_s = 1\nrotation_rad = [4, 0, 0]",
                "rotation_rad",
                "below pi",
            ),
            (
                "kind = 'slew'\nduration_s = 1\naxis = [0, 0, 0]\nangle_rad = 0.1",
                "axis",
                "non-zero",
            ),
            (
                "kind = 'slew'\nstart_s = -1\nduration_s = 1\naxis = [0, 0, 1]\nangle_rad = 0.1",
                "start_s",
                "at least 0",
            ),
        ];
        for (text, key, why) in cases {
            let e = parse(text).expect_err(text);
            assert!(
                e.contains(&format!("`{key}`")) && e.contains(why),
                "{text}\n-> {e}"
            );
        }
        // Unknown keys are parse errors naming the key.
        let e = parse("kind = 'slew'\nduration_s = 1\naxis = [0,0,1]\nangle = 0.1").unwrap_err();
        assert!(e.contains("angle"), "{e}");
    }
}
