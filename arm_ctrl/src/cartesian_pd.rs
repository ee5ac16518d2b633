//! Cartesian PD wrench at the end-effector, eq. (8) (continuous) / eq. (15) (sampled at `T_m`).

use nalgebra::{Matrix6, Vector6};

/// `F_m = K_P Δx − K_D ẋ` (eq. 8 / 15).
///
/// `dx = [Δp; Δφ]` from [`crate::pose_error`] (goal minus actual, world), `xdot` the
/// end-effector twist of eq. (2) `[v; ω]` (world). The result is the wrench `[f; n]` (world,
/// torque about the end-effector point) the controller applies to the end-effector: the
/// spring pulls towards the goal, the damper opposes the motion.
pub fn cartesian_pd(
    kp: &Matrix6<f64>,
    kd: &Matrix6<f64>,
    dx: &Vector6<f64>,
    xdot: &Vector6<f64>,
) -> Vector6<f64> {
    kp * dx - kd * xdot
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_values() {
        let kp = Matrix6::from_diagonal(&Vector6::new(100.0, 100.0, 100.0, 10.0, 10.0, 10.0));
        let kd = Matrix6::from_diagonal(&Vector6::new(20.0, 20.0, 20.0, 2.0, 2.0, 2.0));
        let dx = Vector6::new(0.1, 0.0, -0.2, 0.05, 0.0, 0.0);
        let xd = Vector6::new(0.5, 1.0, 0.0, 0.0, 0.0, -1.0);
        // f = [100*0.1 - 20*0.5, -20*1, 100*(-0.2)], n = [10*0.05, 0, 2*1]
        let f = cartesian_pd(&kp, &kd, &dx, &xd);
        assert_close!(f, Vector6::new(0.0, -20.0, -20.0, 0.5, 0.0, 2.0), 1e-12);
    }
}
