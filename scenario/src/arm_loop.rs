//! The arm loop of a scenario, analysed before it runs: the end effector's operational-space
//! inertia at the initial configuration and the delay margin of the sampled Cartesian PD
//! (`arm_ctrl::loop_margin`), so that a scenario's arm gains can be chosen from `Λ` and their
//! margin written down (`cargo run --release -p scenario --example arm_loop -- FILE`).

use crate::Setup;
use crate::arm_gains::linearize;
use arm_ctrl::{
    SingularInertia, delay_margin_periods, operational_space_inertia_fixed_base, task_modes,
};
use nalgebra::Matrix6;

/// What [`analyse`] finds.
#[derive(Debug, Clone)]
pub struct ArmLoopReport {
    /// `Λ` with the base floating (`J = [J_b J_m]`), kg and kg m^2 blocks.
    pub lambda_floating: Matrix6<f64>,
    /// `Λ` with the base held.
    pub lambda_fixed: Matrix6<f64>,
    /// `(ω_n rad/s, ζ)` of the end-effector task on the floating-base `Λ`.
    pub modes: Vec<(f64, f64)>,
    /// Largest added loop delay (periods of `T_m`, split between `state_to_arm` and
    /// `arm_to_plant`) at which the sampled loop is stable, base under its PD at `T_m`.
    pub margin_base_controlled: Option<usize>,
    /// The same with the base floating (no base control: the smallest inertia the arm meets).
    pub margin_base_floating: Option<usize>,
    /// The search limit (periods): a margin equal to it means "at least".
    pub limit: usize,
}

/// Linearises the scenario's robot at its initial configuration and analyses the arm loop.
pub fn analyse(setup: &Setup, limit: usize) -> Result<ArmLoopReport, SingularInertia> {
    let (robot, lambda_floating) = linearize(setup.model(), &setup.initial().cfg)?;
    let lambda_fixed = operational_space_inertia_fixed_base(&robot.h, &robot.jm)?;
    let arm = setup.arm_gains();
    let base = setup.base_gains();
    let t_m = setup.t_m_s();
    Ok(ArmLoopReport {
        modes: task_modes(&lambda_floating, arm),
        lambda_floating,
        lambda_fixed,
        margin_base_controlled: delay_margin_periods(&robot, arm, Some(base), t_m, limit),
        margin_base_floating: delay_margin_periods(&robot, arm, None, t_m, limit),
        limit,
    })
}
