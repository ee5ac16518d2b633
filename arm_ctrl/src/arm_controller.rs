//! The manipulator controller `C_m` of Fig. 4: eqs. (3)-(8), sampled every `T_m` (eq. 15).

use crate::cartesian_pd::cartesian_pd;
use crate::error::ShapeError;
use crate::transpose_jacobian::transpose_jacobian_torque;
use control_types::PdGains;
use control_types::pose_error;
use nalgebra::{Dim, Matrix, RawStorage, UnitQuaternion, Vector3, Vector6};

/// Measured end-effector state at one fast tick (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmInput {
    /// End-effector position `p_m` (m).
    pub position: Vector3<f64>,
    /// End-effector orientation `R_m` (body to world).
    pub orientation: UnitQuaternion<f64>,
    /// End-effector twist `ẋ_m = J_b ẋ_b + J_m q̇` (eq. 2), `[v; ω]`, computed by the caller.
    pub twist: Vector6<f64>,
}

/// Controller output at one fast tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmOutput {
    /// Cartesian wrench `F_m` (eq. 8), `[f; n]` world; also feeds the base coupling `J_bᵀ F_m`.
    pub f_m: Vector6<f64>,
    /// Pose error `Δx_m = [Δp; Δφ]` (eq. 5), goal minus actual, world.
    pub dx_m: Vector6<f64>,
}

/// End-effector PD with a constant desired pose in the inertial frame (Sec. II-A assumption).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmController {
    gains: PdGains,
    desired_position: Vector3<f64>,
    desired_orientation: UnitQuaternion<f64>,
}

impl ArmController {
    /// Controller with validated gains and a desired pose (world).
    pub fn new(
        gains: PdGains,
        desired_position: Vector3<f64>,
        desired_orientation: UnitQuaternion<f64>,
    ) -> Self {
        Self {
            gains,
            desired_position,
            desired_orientation,
        }
    }

    /// Gains `K_Pm`, `K_Dm`.
    pub fn gains(&self) -> &PdGains {
        &self.gains
    }

    /// Desired position `p_dm` (world, m).
    pub fn desired_position(&self) -> &Vector3<f64> {
        &self.desired_position
    }

    /// Desired orientation `R_d` (body to world).
    pub fn desired_orientation(&self) -> &UnitQuaternion<f64> {
        &self.desired_orientation
    }

    /// Changes the set-point.
    pub fn set_desired_pose(&mut self, position: Vector3<f64>, orientation: UnitQuaternion<f64>) {
        self.desired_position = position;
        self.desired_orientation = orientation;
    }

    /// `Δx_m` (eqs. 3-5) and `F_m` (eq. 15) for one tick.
    pub fn update(&self, input: &ArmInput) -> ArmOutput {
        let dx_m = pose_error(
            &self.desired_position,
            &self.desired_orientation,
            &input.position,
            &input.orientation,
        );
        let f_m = cartesian_pd(self.gains.kp(), self.gains.kd(), &dx_m, &input.twist);
        ArmOutput { f_m, dx_m }
    }

    /// [`Self::update`] followed by `τ = J_mᵀ F_m` (eq. 7) into `tau` (length n, `j_m` 6 × n).
    pub fn update_with_torque<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
        &self,
        input: &ArmInput,
        j_m: &Matrix<f64, R, C, S>,
        tau: &mut [f64],
    ) -> Result<ArmOutput, ShapeError> {
        let out = self.update(input);
        transpose_jacobian_torque(j_m, &out.f_m, tau)?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn controller() -> ArmController {
        let g = PdGains::from_diagonal(
            &[100.0, 100.0, 100.0, 10.0, 10.0, 10.0],
            &[20.0, 20.0, 20.0, 2.0, 2.0, 2.0],
        )
        .unwrap();
        ArmController::new(
            g,
            Vector3::new(0.5, 0.0, 1.0),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.3),
        )
    }

    #[test]
    fn update_is_pd_on_pose_error() {
        let c = controller();
        let input = ArmInput {
            position: Vector3::new(0.4, 0.1, 1.0),
            orientation: UnitQuaternion::identity(),
            twist: Vector6::new(0.0, 0.0, 0.1, 0.0, 0.5, 0.0),
        };
        let out = c.update(&input);
        let s = 0.3_f64.sin();
        assert_close!(out.dx_m, Vector6::new(0.1, -0.1, 0.0, 0.0, s, 0.0), 1e-12);
        let f = Vector6::new(10.0, -10.0, -2.0, 0.0, 10.0 * s - 1.0, 0.0);
        assert_close!(out.f_m, f, 1e-12);

        let j = DMatrix::from_fn(6, 7, |r, c| if r == c { 1.0 } else { 0.0 });
        let mut tau = [0.0; 7];
        let out2 = c.update_with_torque(&input, &j, &mut tau).unwrap();
        assert_eq!(out, out2);
        assert_close!(Vector6::from_column_slice(&tau[..6]), f, 1e-12);
        assert_eq!(tau[6], 0.0);
        let mut short = [0.0; 3];
        assert!(c.update_with_torque(&input, &j, &mut short).is_err());
    }
}
