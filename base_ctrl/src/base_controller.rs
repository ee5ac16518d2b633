//! The base controller `C_b` of Fig. 4: eq. (16) computed at `T_b = n T_m`, zero-order held
//! in between.

use crate::base_jacobian::base_jacobian_transpose_wrench;
use crate::base_pd::base_pd;
use crate::error::BaseError;
use crate::zero_order_hold::ZeroOrderHold;
use control_types::{PdGains, pose_error};
use nalgebra::{UnitQuaternion, Vector3, Vector6};

/// Measurements the base controller samples at an update tick (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseInput {
    /// Base CoM position `p_b` (m).
    pub position: Vector3<f64>,
    /// Base orientation (body to world).
    pub orientation: UnitQuaternion<f64>,
    /// Base twist `ẋ_b = [v_com; ω]`.
    pub twist: Vector6<f64>,
    /// End-effector position, for `r = p_ee − p_b` in `J_b` (m).
    pub ee_position: Vector3<f64>,
    /// Arm wrench `F_m` of the same tick (eq. 16 uses `F_m(k_b)`).
    pub f_m: Vector6<f64>,
}

/// One evaluation of eq. (16), held between updates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseOutput {
    /// `F_b` (eq. 16): wrench applied to the base at its CoM, world. Excludes any PC force.
    pub f_b: Vector6<f64>,
    /// `Δx_b` (eq. 6), goal minus actual.
    pub dx_b: Vector6<f64>,
    /// Coupling term `J_bᵀ F_m`.
    pub jb_t_fm: Vector6<f64>,
}

/// Slow-rate base PD with coupling (eq. 16) and its zero-order hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseController {
    gains: PdGains,
    desired_position: Vector3<f64>,
    desired_orientation: UnitQuaternion<f64>,
    hold: ZeroOrderHold<BaseOutput>,
}

impl BaseController {
    /// `n = T_b / T_m ≥ 1` (see [`crate::rate_ratio`]). Desired pose is the base CoM pose in
    /// the world frame. The held output is zero until the first update tick.
    pub fn new(
        gains: PdGains,
        desired_position: Vector3<f64>,
        desired_orientation: UnitQuaternion<f64>,
        n: u32,
    ) -> Result<Self, BaseError> {
        Ok(Self {
            gains,
            desired_position,
            desired_orientation,
            hold: ZeroOrderHold::new(n, BaseOutput::default())?,
        })
    }

    /// Eq. (16) evaluated now, without touching the hold.
    pub fn compute(&self, input: &BaseInput) -> BaseOutput {
        eq16(
            &self.gains,
            &self.desired_position,
            &self.desired_orientation,
            input,
        )
    }

    /// Fast tick `k`: recomputes `F_b` if `k % n == 0`, else returns the held `F_b`.
    /// `input` is only read on update ticks. See [`Self::updated`].
    pub fn tick(&mut self, k: u64, input: &BaseInput) -> Vector6<f64> {
        let (g, p_d, q_d) = (
            &self.gains,
            &self.desired_position,
            &self.desired_orientation,
        );
        self.hold.sample(k, || eq16(g, p_d, q_d, input)).f_b
    }

    /// [`Self::tick`] against a moving reference sampled at `t_s` (the update tick's state
    /// time) and held with `F_b` ([`crate::eq16_tracking`]).
    pub fn tick_tracking(
        &mut self,
        k: u64,
        t_s: f64,
        input: &BaseInput,
        reference: &trajectory::Reference,
    ) -> Vector6<f64> {
        let g = &self.gains;
        self.hold
            .sample(k, || crate::eq16_tracking(g, reference, t_s, input))
            .f_b
    }

    /// Whether the last [`Self::tick`] was an update tick.
    pub fn updated(&self) -> bool {
        self.hold.updated()
    }

    /// Whether fast tick `k` will be an update tick.
    pub fn is_update_tick(&self, k: u64) -> bool {
        self.hold.is_update_tick(k)
    }

    /// The held output (F_b, Δx_b, J_bᵀF_m of the last update).
    pub fn output(&self) -> BaseOutput {
        self.hold.held()
    }

    /// `n = T_b / T_m`.
    pub fn ratio(&self) -> u32 {
        self.hold.ratio()
    }

    /// Gains `K_Pb`, `K_Db`.
    pub fn gains(&self) -> &PdGains {
        &self.gains
    }

    /// Desired base CoM position (world).
    pub fn desired_position(&self) -> &Vector3<f64> {
        &self.desired_position
    }

    /// Desired base orientation (body to world).
    pub fn desired_orientation(&self) -> &UnitQuaternion<f64> {
        &self.desired_orientation
    }

    /// Changes the set-point (takes effect at the next update tick).
    pub fn set_desired_pose(&mut self, position: Vector3<f64>, orientation: UnitQuaternion<f64>) {
        self.desired_position = position;
        self.desired_orientation = orientation;
    }
}

fn eq16(
    gains: &PdGains,
    p_d: &Vector3<f64>,
    q_d: &UnitQuaternion<f64>,
    input: &BaseInput,
) -> BaseOutput {
    let dx_b = pose_error(p_d, q_d, &input.position, &input.orientation);
    let r = input.ee_position - input.position;
    let jb_t_fm = base_jacobian_transpose_wrench(&r, &input.f_m);
    let f_b = base_pd(gains.kp(), gains.kd(), &dx_b, &input.twist, &jb_t_fm);
    BaseOutput { f_b, dx_b, jb_t_fm }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctrl(n: u32) -> BaseController {
        let g = PdGains::from_diagonal(
            &[10.0, 10.0, 10.0, 5.0, 5.0, 5.0],
            &[2.0, 2.0, 2.0, 1.0, 1.0, 1.0],
        )
        .unwrap();
        BaseController::new(g, Vector3::zeros(), UnitQuaternion::identity(), n).unwrap()
    }

    fn input(x: f64) -> BaseInput {
        BaseInput {
            position: Vector3::new(x, 0.0, 0.0),
            orientation: UnitQuaternion::identity(),
            twist: Vector6::new(0.0, 0.5, 0.0, 0.0, 0.0, 0.0),
            ee_position: Vector3::new(x, 0.0, 1.0),
            f_m: Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        }
    }

    #[test]
    fn eq16_hand_value() {
        // Δx = (-1,0,0,..), r = (0,0,1), F_m = (1,0,0; 0,0,0): J_bᵀF_m = (1,0,0; 0,1,0).
        let out = ctrl(1).compute(&input(1.0));
        assert_close!(
            out.jb_t_fm,
            Vector6::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0),
            1e-15
        );
        assert_close!(out.f_b, Vector6::new(-9.0, -1.0, 0.0, 0.0, 1.0, 0.0), 1e-15);
    }

    #[test]
    fn holds_between_update_ticks() {
        let mut c = ctrl(3);
        let mut outs = Vec::new();
        for k in 0..7_u64 {
            let f = c.tick(k, &input(k as f64));
            outs.push((f[0], c.updated()));
        }
        // F_b.x = -10 x + 1 sampled at k = 0, 3, 6.
        let exp = [
            (1.0, true),
            (1.0, false),
            (1.0, false),
            (-29.0, true),
            (-29.0, false),
            (-29.0, false),
            (-59.0, true),
        ];
        assert_eq!(outs, exp);
        assert_eq!(c.output(), ctrl(3).compute(&input(6.0)));
        assert!(c.is_update_tick(9) && !c.is_update_tick(10));
        assert!(
            BaseController::new(*c.gains(), Vector3::zeros(), UnitQuaternion::identity(), 0)
                .is_err()
        );
    }
}
