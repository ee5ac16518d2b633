//! The start-state handshake: the robot's first state must be the scenario's `[initial]`.
//!
//! The controllers' setpoints are absolute (the desired poses are the scenario's initial poses
//! moved by its initial errors), so a robot that starts elsewhere starts with another error than
//! the scenario says: 0.3 rad off on joint 1 makes the first torque 43.6 N m instead of 12. The
//! bridge therefore compares the first state with the scenario's initial state, field by field,
//! and refuses to start (stopping the robot) when anything is off by more than the tolerances of
//! `[bridge]`, naming every difference.

use crate::wire::StateMsg;
use messages::PlantState;
use scenario::StartTolerance;
use std::fmt::Write;

/// What differs, one line per field beyond its tolerance; empty when the start is accepted.
pub fn start_differences(
    expected: &PlantState,
    got: &StateMsg,
    tol: &StartTolerance,
    joint_names: &[String],
) -> Vec<String> {
    let mut out = Vec::new();
    if got.n_joints as usize != expected.joints() {
        out.push(format!(
            "n_joints = {}, the scenario's robot has {} actuated joints",
            got.n_joints,
            expected.joints()
        ));
    }
    let mut field = |name: String, got: f64, want: f64, unit: &str, tol: f64| {
        if (got - want).abs() > tol || !got.is_finite() {
            let mut s = String::new();
            let _ = write!(
                s,
                "{name} = {got:.6} {unit}, the scenario says {want:.6} (off by {:.6}, tolerance {tol})",
                got - want
            );
            out.push(s);
        }
    };
    for j in 0..expected.joints().min(got.n_joints as usize) {
        let name = joint_names.get(j).map_or("?", String::as_str);
        field(
            format!("joint {} (`{name}`) q", j + 1),
            got.q[j],
            expected.q[j],
            "rad",
            tol.angle_rad,
        );
        field(
            format!("joint {} (`{name}`) dq", j + 1),
            got.dq[j],
            expected.dq[j],
            "rad/s",
            tol.rate,
        );
    }
    const AXES: [&str; 3] = ["x", "y", "z"];
    for (i, axis) in AXES.iter().enumerate() {
        field(
            format!("base_pos.{axis}"),
            got.base_pos[i],
            expected.base_pos[i],
            "m",
            tol.position_m,
        );
        field(
            format!("base_vel.{axis}"),
            got.base_vel[i],
            expected.base_vel[i],
            "m/s",
            tol.rate,
        );
        field(
            format!("base_omega.{axis}"),
            got.base_omega[i],
            expected.base_omega[i],
            "rad/s",
            tol.rate,
        );
    }
    // The angle of the rotation between the two orientations: 2 acos |<q_a, q_b>| (unit
    // quaternions [w, x, y, z]; the sign of a quaternion does not matter).
    let (a, b) = (&got.base_quat, &expected.base_quat);
    let dot: f64 = (0..4).map(|i| a[i] * b[i]).sum();
    let norm: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    let angle = 2.0 * (dot.abs() / norm.max(f64::MIN_POSITIVE)).min(1.0).acos();
    field(
        "base orientation (angle to the scenario's)".into(),
        angle,
        0.0,
        "rad",
        tol.angle_rad,
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn expected() -> PlantState {
        PlantState {
            n_joints: 7,
            q: messages::joint_array(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]),
            base_quat: [1.0, 0.0, 0.0, 0.0],
            ..PlantState::default()
        }
    }

    const TOL: StartTolerance = StartTolerance {
        angle_rad: 0.01,
        position_m: 0.01,
        rate: 0.01,
    };

    fn names() -> Vec<String> {
        (1..=7).map(|j| format!("lwr_a{j}")).collect()
    }

    #[test]
    fn the_scenarios_own_state_is_accepted_and_small_offsets_too() {
        let mut got = StateMsg::from_plant(&expected(), 0);
        assert!(start_differences(&expected(), &got, &TOL, &names()).is_empty());
        got.q[3] += 0.009;
        got.base_pos[2] -= 0.009;
        assert!(start_differences(&expected(), &got, &TOL, &names()).is_empty());
    }

    #[test]
    fn every_field_off_is_named() {
        let mut got = StateMsg::from_plant(&expected(), 0);
        got.q[0] = 0.3;
        got.base_vel[1] = 0.05;
        // 0.1 rad about z.
        got.base_quat = [(0.05f64).cos(), 0.0, 0.0, (0.05f64).sin()];
        let d = start_differences(&expected(), &got, &TOL, &names());
        assert_eq!(d.len(), 3, "{d:?}");
        assert!(
            d[0].contains("joint 1 (`lwr_a1`) q = 0.300000 rad"),
            "{d:?}"
        );
        assert!(d[0].contains("off by 0.300000"), "{d:?}");
        assert!(d[1].contains("base_vel.y"), "{d:?}");
        assert!(
            d[2].contains("base orientation") && d[2].contains("0.100000"),
            "{d:?}"
        );
    }

    #[test]
    fn a_quaternion_of_the_other_sign_is_the_same_orientation() {
        let mut got = StateMsg::from_plant(&expected(), 0);
        got.base_quat = [-1.0, 0.0, 0.0, 0.0];
        assert!(start_differences(&expected(), &got, &TOL, &names()).is_empty());
    }
}
