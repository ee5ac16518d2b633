//! `[tracking]`: moving references for the base and the end effector (the tracking case).
//!
//! ```toml
//! [tracking.ee]            # the end effector; absent: its set-point is held
//! kind = "min_jerk"        # "min_jerk" | "slew" | "circle" | "waypoints" (trajectory crate)
//! duration_s = 10.0
//! displacement_m = [0.3, 0.0, 0.0]
//! [tracking.base]          # the base's centre of mass; absent: held
//! kind = "slew"
//! duration_s = 20.0
//! axis = [0.0, 0.0, 1.0]
//! angle_rad = 0.17453292519943295
//! ```
//! Each trajectory moves its target's set-point (the pose `[initial]`'s errors define, eqs.
//! 3-6) in world axes: `p_ref(t) = p_d + Δp(t)`, `R_ref(t) = Q(t) R_d`. Every node evaluates
//! the reference itself at each state's time, so no message carries it.

use crate::FieldError;
use crate::desired_poses::Pose;
use serde::{Deserialize, Serialize};
use trajectory::{Reference, TrajectoryConfig};

/// The `[tracking]` table.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Tracking {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ee: Option<TrajectoryConfig>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<TrajectoryConfig>,
}

impl Tracking {
    /// No trajectory: the paper's regulation case.
    pub fn is_empty(&self) -> bool {
        self.ee.is_none() && self.base.is_none()
    }
}

/// The reference of the target `name` (`ee`, `base`) from its set-point and its table, or the
/// refused key (`tracking.<name>.<key>`).
pub(crate) fn reference(
    name: &str,
    set_point: &Pose,
    config: Option<&TrajectoryConfig>,
) -> Result<Reference, FieldError> {
    let trajectory = config
        .map(|c| c.build())
        .transpose()
        .map_err(|e| FieldError::new(e.key, e.reason).within(&format!("tracking.{name}")))?;
    Ok(Reference {
        position: set_point.0,
        orientation: set_point.1,
        trajectory,
    })
}
