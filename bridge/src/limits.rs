//! The robot's joint limits, enforced on every command before it leaves the bridge.
//!
//! The controllers know nothing of actuator limits (the paper's laws, eqs. 8 and 15, are
//! unbounded) and the simulated plant does not enforce them, but a real drive must never be
//! asked for more than it is rated for. So the bridge, the last place the commands pass before
//! the robot, applies the URDF's `<limit effort velocity>` to the joint torques:
//!
//! * **velocity**: a joint measured faster than its limit gets no torque from the controllers
//!   but the safe state's damping `tau_j = -d_q dq_j` (`[watchdog.safe_state]`), which only
//!   brakes it, until it is back under the limit (a torque-controlled joint cannot be held to a
//!   rate, only kept from being driven beyond it);
//! * **effort**: every joint torque is clamped to `[-effort_j, effort_j]` (N m).
//!
//! Each limited joint and period is counted (`summary.json`, `inputs.limits`). The base wrench
//! is not limited: the URDF gives the floating base no actuator limits.

use crate::wire::CommandMsg;
use serde::Serialize;

/// The limits of the robot's joints and what enforcing them did.
#[derive(Clone, Debug)]
pub struct Limits {
    effort: Vec<f64>,
    velocity: Vec<f64>,
    damping: f64,
    counts: LimitCounts,
}

/// What the limits changed (the `"limits"` entry of the bridge's `summary.json` inputs).
/// Every per-joint list has one entry per joint of the robot (sized once, at construction).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LimitCounts {
    /// Effort limits (N m; N for a prismatic joint) and velocity limits (rad/s; m/s) enforced,
    /// per joint (`null`: none).
    pub effort_nm: Vec<Option<f64>>,
    pub velocity_radps: Vec<Option<f64>>,
    /// Commands the limits saw.
    pub commands: u64,
    /// Commands in which a joint's torque was clamped to its effort limit, per joint.
    pub effort_saturated: Vec<u64>,
    /// Commands in which a joint over its velocity limit was braked, per joint.
    pub velocity_limited: Vec<u64>,
    /// Commands with any joint limited.
    pub commands_limited: u64,
    /// Largest torque the controllers asked for, per joint (N m), before the limits.
    pub max_requested_abs_tau_nm: Vec<f64>,
}

impl Limits {
    /// `effort` (N m) and `velocity` (rad/s) per joint (`inf`: no limit), one entry per joint
    /// of the robot (at most [`crate::wire::MAX_JOINTS`]; a missing velocity is no limit);
    /// `damping` (N m s/rad) brakes a joint over its velocity limit.
    pub fn new(effort: &[f64], velocity: &[f64], damping: f64) -> Self {
        let nj = effort.len().min(crate::wire::MAX_JOINTS);
        let get = |v: &[f64], j: usize| v.get(j).copied().unwrap_or(f64::INFINITY);
        let effort: Vec<f64> = (0..nj).map(|j| get(effort, j)).collect();
        let velocity: Vec<f64> = (0..nj).map(|j| get(velocity, j)).collect();
        let finite = |x: &f64| x.is_finite().then_some(*x);
        Self {
            counts: LimitCounts {
                effort_nm: effort.iter().map(finite).collect(),
                velocity_radps: velocity.iter().map(finite).collect(),
                effort_saturated: vec![0; nj],
                velocity_limited: vec![0; nj],
                max_requested_abs_tau_nm: vec![0.0; nj],
                ..LimitCounts::default()
            },
            effort,
            velocity,
            damping,
        }
    }

    /// The limits of `model`'s joints, braking with the scenario's safe-state damping.
    pub fn of_model(model: &model::Model, safe: &plant::SafeState) -> Self {
        Self::new(
            &model.effort_limits,
            &model.velocity_limits,
            safe.joint_damping_nmsprad,
        )
    }

    /// Enforces the limits on the robot's joints of `c`, with `dq` the newest measured joint
    /// rates (rad/s; the first entries, one per joint). No allocation.
    pub fn apply(&mut self, c: &mut CommandMsg, dq: &[f64]) {
        let nj = self.effort.len();
        let n = &mut self.counts;
        n.commands += 1;
        let mut any = false;
        for (j, (tau, &rate)) in c.tau[..nj].iter_mut().zip(dq).enumerate() {
            n.max_requested_abs_tau_nm[j] = n.max_requested_abs_tau_nm[j].max(tau.abs());
            if rate.abs() > self.velocity[j] {
                *tau = -self.damping * rate;
                n.velocity_limited[j] += 1;
                any = true;
            }
            let e = self.effort[j];
            if tau.abs() > e {
                *tau = tau.clamp(-e, e);
                n.effort_saturated[j] += 1;
                any = true;
            }
        }
        if any {
            n.commands_limited += 1;
        }
    }

    /// The joints limited: the robot's joint count.
    pub fn joints(&self) -> usize {
        self.effort.len()
    }

    pub fn counts(&self) -> &LimitCounts {
        &self.counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> Limits {
        Limits::new(
            &[176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0],
            &[1.9; 7],
            2.0,
        )
    }

    #[test]
    fn torques_within_the_limits_pass_unchanged() {
        let mut l = limits();
        let mut c = CommandMsg {
            tau: messages::joint_array(&[12.0, -170.0, 99.0, 0.0, -100.0, 38.0, -37.9]),
            ..CommandMsg::default()
        };
        let before = c;
        l.apply(&mut c, &[1.0, -1.9, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(c, before);
        assert_eq!(l.counts().commands, 1);
        assert_eq!(l.counts().commands_limited, 0);
    }

    #[test]
    fn torques_beyond_the_effort_limit_are_clamped_and_counted() {
        let mut l = limits();
        let mut c = CommandMsg {
            tau: messages::joint_array(&[200.0, 0.0, 0.0, 0.0, 0.0, 0.0, -2600.0]),
            base_wrench: [1e4; 6],
            ..CommandMsg::default()
        };
        l.apply(&mut c, &[0.0; 7]);
        assert_eq!(c.tau[..7], [176.0, 0.0, 0.0, 0.0, 0.0, 0.0, -38.0]);
        assert_eq!(c.base_wrench, [1e4; 6], "the base has no limits");
        let n = l.counts();
        assert_eq!(n.effort_saturated, [1, 0, 0, 0, 0, 0, 1]);
        assert_eq!(n.commands_limited, 1);
        assert_eq!(n.max_requested_abs_tau_nm[6], 2600.0);
        assert_eq!(n.effort_nm[6], Some(38.0));
    }

    #[test]
    fn a_joint_over_its_velocity_limit_is_only_braked() {
        let mut l = limits();
        // Joint 2 too fast and pushed further: the push is replaced by damping. Joint 7 too
        // fast at 100 rad/s: the damping itself saturates at the effort limit.
        let mut c = CommandMsg {
            tau: messages::joint_array(&[0.0, 50.0, 0.0, 0.0, 0.0, 0.0, 10.0]),
            ..CommandMsg::default()
        };
        l.apply(&mut c, &[0.0, 2.5, 0.0, 0.0, 0.0, 0.0, 100.0]);
        assert_eq!(c.tau[1], -5.0);
        assert_eq!(c.tau[6], -38.0);
        let n = l.counts();
        assert_eq!(n.velocity_limited, [0, 1, 0, 0, 0, 0, 1]);
        assert_eq!(n.effort_saturated, [0, 0, 0, 0, 0, 0, 1]);
    }

    #[test]
    fn a_joint_without_limits_is_left_alone() {
        let mut l = Limits::new(&[f64::INFINITY; 7], &[f64::INFINITY; 7], 2.0);
        let mut c = CommandMsg {
            tau: [1e6; crate::wire::MAX_JOINTS],
            ..CommandMsg::default()
        };
        l.apply(&mut c, &[1e3; 7]);
        assert_eq!(c.tau, [1e6; crate::wire::MAX_JOINTS]);
        assert_eq!(l.counts().effort_nm, [None; 7]);
    }

    #[test]
    fn only_the_robots_joints_are_limited() {
        // Three joints: slots past them are no joint and are left as they came.
        let mut l = Limits::new(&[5.0; 3], &[1.0; 3], 2.0);
        let mut c = CommandMsg {
            tau: [100.0; crate::wire::MAX_JOINTS],
            ..CommandMsg::default()
        };
        l.apply(&mut c, &[0.0; 3]);
        assert_eq!(c.tau[..4], [5.0, 5.0, 5.0, 100.0]);
        assert_eq!(l.counts().effort_saturated, [1, 1, 1]);
    }
}
