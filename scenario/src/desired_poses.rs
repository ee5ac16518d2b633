//! The set-points of both controllers: the initial poses moved by `[initial]`'s errors,
//! `p_d = p(0) + dp`, `R_d = exp([dphi]x) R(0)` (world rotation vector), so that the errors at
//! `t = 0` are exactly those written (eqs. 3-6).

use crate::Initial;
use model::{Data, Model, forward_kinematics};
use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use plant::RobotState;

/// A pose in world: position (m) and orientation.
pub type Pose = (Vector3<f64>, UnitQuaternion<f64>);

/// The desired poses of the base (its centre of mass, eq. 16) and of the end effector
/// (eq. 15).
pub(crate) struct DesiredPoses {
    pub base: Pose,
    pub ee: Pose,
}

/// The desired poses for a robot starting at `initial`, with the errors of `ini`.
pub(crate) fn desired_poses(model: &Model, initial: &RobotState, ini: &Initial) -> DesiredPoses {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &initial.cfg);
    let ee_q =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(data.ee.rotation));
    let moved = |error: &[f64; 3], q: UnitQuaternion<f64>| {
        UnitQuaternion::from_scaled_axis(Vector3::from(*error)) * q
    };
    DesiredPoses {
        base: (
            initial.cfg.base_pos + Vector3::from(ini.base_pos_error_m),
            moved(&ini.base_rot_error_rad, initial.cfg.base_quat),
        ),
        ee: (
            data.ee.translation + Vector3::from(ini.ee_pos_error_m),
            moved(&ini.ee_rot_error_rad, ee_q),
        ),
    }
}
