//! The energy stored in the base controller's spring: a choice for `E(0)` (eqs. 17, 20) and
//! the bound of the spring budget (`Budget::Spring`).

use control_types::pose_error;
use nalgebra::{UnitQuaternion, Vector3, Vector6};

/// Per-dof `½ k_i Δx_i²` (J) for diagonal stiffness `kp_diag` and initial base pose error
/// `dx` (eq. 6). With `E(0) = 0` the observer reads the spring's legitimate discharge as
/// activity; this is the natural initial storage. For rotation dofs it is the small-angle
/// value (the exact potential of the `sin θ` spring is `k (1 − cos θ)`).
pub fn spring_energy_per_dof(kp_diag: &[f64; 6], dx: &Vector6<f64>) -> [f64; 6] {
    let mut e = [0.0; 6];
    for (i, ei) in e.iter_mut().enumerate() {
        *ei = 0.5 * kp_diag[i] * dx[i] * dx[i];
    }
    e
}

/// The base controller's spring: its stiffness `K_Pb` (diagonal, eq. 16) and set-point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseSpring {
    /// Diagonal of `K_Pb` (N/m x3, N m/rad x3).
    pub kp: [f64; 6],
    /// Desired base CoM position (world, m).
    pub position: Vector3<f64>,
    /// Desired base orientation (body to world).
    pub orientation: UnitQuaternion<f64>,
}

impl BaseSpring {
    /// `½ k_i Δx_i²` per dof at the base pose `(position, orientation)`, with `Δx_b` the pose
    /// error of eq. (6) that the base controller uses (rotation part `sin θ · axis`).
    pub fn stored(
        &self,
        position: &Vector3<f64>,
        orientation: &UnitQuaternion<f64>,
    ) -> Vector6<f64> {
        let dx = pose_error(&self.position, &self.orientation, position, orientation);
        Vector6::from(spring_energy_per_dof(&self.kp, &dx))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_k_x_squared() {
        let e = spring_energy_per_dof(
            &[100.0, 0.0, 2.0, 1.0, 1.0, 4.0],
            &Vector6::new(0.1, 5.0, -1.0, 0.0, 0.5, -0.5),
        );
        assert_eq!(e, [0.5, 0.0, 1.0, 0.0, 0.125, 0.5]);
    }

    #[test]
    fn the_spring_holds_half_k_dx_squared_of_the_pose_error() {
        let spring = BaseSpring {
            kp: [500.0, 500.0, 500.0, 100.0, 100.0, 100.0],
            position: Vector3::new(0.1, 0.05, -0.05),
            orientation: UnitQuaternion::from_scaled_axis(Vector3::new(0.1, 0.0, 0.0)),
        };
        let e = spring.stored(&Vector3::zeros(), &UnitQuaternion::identity());
        let s = 0.1_f64.sin();
        let want = Vector6::new(2.5, 0.625, 0.625, 50.0 * s * s, 0.0, 0.0);
        assert!((e - want).amax() < 1e-12, "{e}");
    }
}
