//! The arm controller's gains from the `[arm]` table: diagonal `K_Dm` as written, or `K_Dm` from
//! the end effector's operational-space inertia at the initial configuration
//! (`arm_ctrl::modal_damping`), held constant for the run as eq. (15) assumes.

use arm_ctrl::{
    ArmDamping, ArmGainsConfig, LinearizedRobot, ParamError, PdGains, SingularInertia,
    modal_damping, operational_space_inertia,
};
use model::{Configuration, Data, Model, crba, jacobians};
use nalgebra::{DMatrix, Matrix6, Vector6};

/// `H`, `J_b`, `J_m` at `cfg` and the floating-base `Λ = (J H⁻¹ Jᵀ)⁻¹`, `J = [J_b J_m]` (eq. 2).
pub(crate) fn linearize(
    model: &Model,
    cfg: &Configuration,
) -> Result<(LinearizedRobot, Matrix6<f64>), SingularInertia> {
    let mut data = Data::new(model);
    let h = crba(model, &mut data, cfg).clone();
    jacobians(model, &mut data, cfg);
    let n = model.nj();
    let mut j = DMatrix::zeros(6, model.nv());
    j.view_mut((0, 0), (6, 6)).copy_from(&data.jb);
    j.view_mut((0, 6), (6, n)).copy_from(&data.jm);
    let lambda = operational_space_inertia(&h, &j)?;
    Ok((
        LinearizedRobot {
            h,
            jb: data.jb,
            jm: data.jm.clone(),
        },
        lambda,
    ))
}

/// Why the arm's gains could not be made.
#[derive(Debug)]
pub(crate) enum ArmGainsError {
    Param(ParamError),
    Singular(SingularInertia),
}

/// `K_Pm`, `K_Dm` of eq. (15) from the table and, for `damping_ratio`, the robot at `cfg`.
pub(crate) fn arm_gains(
    table: &ArmGainsConfig,
    model: &Model,
    cfg: &Configuration,
) -> Result<PdGains, ArmGainsError> {
    match table.damping().map_err(ArmGainsError::Param)? {
        ArmDamping::Diagonal(kd) => {
            PdGains::from_diagonal(&table.kp, &kd).map_err(ArmGainsError::Param)
        }
        ArmDamping::Ratio(zeta) => {
            let (_, lambda) = linearize(model, cfg).map_err(ArmGainsError::Singular)?;
            let kp = Matrix6::from_diagonal(&Vector6::from(table.kp));
            let kd = modal_damping(&lambda, &kp, zeta).map_err(ArmGainsError::Singular)?;
            PdGains::new(kp, kd).map_err(ArmGainsError::Param)
        }
    }
}
