//! What the arm controller needs to track: the end effector's reference and the inertia of
//! its feed-forward (`crate::tracking_pd`).

use crate::{ArmInput, ArmOutput, PdGains, pose_error, tracking_pd};
use nalgebra::Matrix6;
use trajectory::Reference;

/// The end effector's moving reference (world) and `Λ₀`, the floating-base operational-space
/// inertia at the initial configuration (kg, kg m²), for the feed-forward `Λ₀ ẍ_ref`.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmTracking {
    pub reference: Reference,
    pub lambda0: Matrix6<f64>,
}

impl ArmTracking {
    /// `Δx_m` against the reference at `t_s` (the state's time) and `F_m` of
    /// [`tracking_pd`].
    pub fn update(&self, gains: &PdGains, t_s: f64, input: &ArmInput) -> ArmOutput {
        let r = self.reference.sample(t_s);
        let dx_m = pose_error(
            &r.position,
            &r.orientation,
            &input.position,
            &input.orientation,
        );
        let f_m = tracking_pd(
            gains.kp(),
            gains.kd(),
            &dx_m,
            &input.twist,
            &r.twist,
            &self.lambda0,
            &r.acceleration,
        );
        ArmOutput { f_m, dx_m }
    }
}
