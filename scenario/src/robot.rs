//! The scenario's robot: its URDF (`robot`, relative to the scenario file) loaded with the
//! scenario's end effector, accepted inertias and locked joints, with as many joints as the
//! messages carry.

use crate::{FieldError, ScenarioError, ScenarioFile};
use messages::MAX_JOINTS;
use model::{Model, ModelOptions};
use std::path::Path;

/// Loads the robot of `file`, read from `path`; errors name the scenario and `robot`.
pub(crate) fn load_robot(file: &ScenarioFile, path: &Path) -> Result<Model, ScenarioError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let robot = dir.join(&file.robot);
    let options = ModelOptions {
        ee_link: file.ee_link.clone(),
        accept_nonphysical_inertia: file.accept_nonphysical_inertia.clone(),
        locked_joints: file
            .locked_joints
            .iter()
            .map(|name| (name.clone(), 0.0))
            .collect(),
        ..Default::default()
    };
    let model = match &file.mount {
        None => Model::from_urdf_file(&robot, &options),
        Some(mount) => {
            let (base, pose) = mount.spec(dir).map_err(|e| e.in_file(path))?;
            Model::from_composition(&base, &robot, &pose, &options)
        }
    }
    .map_err(|error| ScenarioError::Robot {
        path: path.to_path_buf(),
        error,
    })?;
    let nj = model.nj();
    if !(1..=MAX_JOINTS).contains(&nj) {
        return Err(FieldError::new(
            "robot",
            format!(
                "{} has {nj} actuated joints; the stack's messages carry 1 to {MAX_JOINTS}",
                robot.display(),
            ),
        )
        .in_file(path));
    }
    check_joint_counts(file, nj).map_err(|e| e.in_file(path))?;
    Ok(model)
}

/// `initial.q_rad` has one entry per joint, `initial.dq_radps` one per joint or none.
fn check_joint_counts(file: &ScenarioFile, nj: usize) -> Result<(), FieldError> {
    let ini = &file.initial;
    if ini.q_rad.len() != nj {
        return Err(FieldError::new(
            "initial.q_rad",
            format!(
                "has {} entries; the robot has {nj} actuated joints",
                ini.q_rad.len()
            ),
        ));
    }
    if !ini.dq_radps.is_empty() && ini.dq_radps.len() != nj {
        return Err(FieldError::new(
            "initial.dq_radps",
            format!(
                "has {} entries; the robot has {nj} actuated joints (or leave it out: all zero)",
                ini.dq_radps.len()
            ),
        ));
    }
    Ok(())
}
