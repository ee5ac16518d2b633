/// The plant's state at tick `tick` (time `t_s = tick * T_m`), published every `T_m`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantState {
    pub tick: u64,
    /// Monotonic clock of the publisher when published (ns), for latency measurement.
    pub stamp_ns: u64,
    pub t_s: f64,
    /// Joints this state carries, `1..=MAX_JOINTS`: `q[..n_joints]` and `dq[..n_joints]` are
    /// the robot's, the rest zero. A `u64` so that the `#[repr(C)]` layout has no padding.
    pub n_joints: u64,
    /// Base centre of mass in world (m).
    pub base_pos: [f64; 3],
    /// Base orientation, base to world, `[w, x, y, z]`.
    pub base_quat: [f64; 4],
    /// Joint angles (rad).
    pub q: [f64; super::MAX_JOINTS],
    /// Base centre-of-mass velocity in world (m/s).
    pub base_vel: [f64; 3],
    /// Base angular velocity in world (rad/s).
    pub base_omega: [f64; 3],
    /// Joint rates (rad/s).
    pub dq: [f64; super::MAX_JOINTS],
    /// Passivity-controller wrench that acted on the base over the last period, as the plant
    /// applied it (zero when no PC acted). The passivity observer accounts this, not what it
    /// asked for, so held, delayed or lost PC commands are honestly counted (eq. 19).
    pub pc_applied: [f64; 6],
    /// The base controller's wrench (`F_b` of eq. 16, without the PC's) that acted on the base
    /// over the last period, as the plant held it. The observer's exact sampling books this,
    /// not the command it received itself, so a base command lost or late on its way to the
    /// plant is booked as what the base felt (README, "The damping limit").
    pub base_applied: [f64; 6],
}

crate::zero_copy_send!(PlantState {
    tick,
    stamp_ns,
    t_s,
    n_joints,
    base_pos,
    base_quat,
    q,
    base_vel,
    base_omega,
    dq,
    pc_applied,
    base_applied
});

impl PlantState {
    /// The joint count, clamped to the capacity (a corrupted count never indexes past it).
    pub fn joints(&self) -> usize {
        super::joint_count(self.n_joints)
    }

    /// The robot's joint angles, `q[..n_joints]` (rad).
    pub fn joint_q(&self) -> &[f64] {
        &self.q[..self.joints()]
    }

    /// The robot's joint rates, `dq[..n_joints]` (rad/s).
    pub fn joint_dq(&self) -> &[f64] {
        &self.dq[..self.joints()]
    }

    /// The base orientation (`base_quat`, `[w, x, y, z]`, body to world) as a unit quaternion:
    /// the one conversion every reader of a state uses (plant, bridge, controllers), so that
    /// all see the same rotation to the last bit. A unit quaternion (as the plant sends it,
    /// normalised after each RK4 step) is kept bit for bit; anything else (a hand-written or
    /// corrupted message) is normalised.
    pub fn base_orientation(&self) -> nalgebra::UnitQuaternion<f64> {
        let [w, x, y, z] = self.base_quat;
        let q = nalgebra::Quaternion::new(w, x, y, z);
        if (q.norm_squared() - 1.0).abs() < 1e-12 {
            nalgebra::UnitQuaternion::new_unchecked(q)
        } else {
            nalgebra::UnitQuaternion::new_normalize(q)
        }
    }

    /// The base twist `xdot_b = [v; omega]` of eq. (2).
    pub fn base_twist(&self) -> [f64; 6] {
        let (v, w) = (self.base_vel, self.base_omega);
        [v[0], v[1], v[2], w[0], w[1], w[2]]
    }

    /// Whether every number is finite (the divergence guard's first check).
    pub fn is_finite(&self) -> bool {
        self.t_s.is_finite()
            && [
                &self.base_pos[..],
                &self.base_quat,
                &self.q,
                &self.base_vel,
                &self.base_omega,
                &self.dq,
                &self.pc_applied,
                &self.base_applied,
            ]
            .iter()
            .all(|s| s.iter().all(|x| x.is_finite()))
    }
}
