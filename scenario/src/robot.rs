//! The scenario's robot: its URDF (`robot`, relative to the scenario file) loaded with the
//! scenario's end effector and accepted inertias, with as many joints as the messages carry.

use crate::{FieldError, ScenarioError, ScenarioFile};
use messages::ARM_DOF;
use model::{Model, ModelOptions};
use std::path::Path;

/// Loads the robot of `file`, read from `path`; errors name the scenario and `robot`.
pub(crate) fn load_robot(file: &ScenarioFile, path: &Path) -> Result<Model, ScenarioError> {
    let robot = path.parent().unwrap_or(Path::new(".")).join(&file.robot);
    let options = ModelOptions {
        ee_link: file.ee_link.clone(),
        accept_nonphysical_inertia: file.accept_nonphysical_inertia.clone(),
        ..Default::default()
    };
    let model = Model::from_urdf_file(&robot, &options).map_err(|error| ScenarioError::Robot {
        path: path.to_path_buf(),
        error,
    })?;
    if model.nj() != ARM_DOF {
        return Err(FieldError::new(
            "robot",
            format!(
                "{} has {} joints; the stack's messages are built for {ARM_DOF}",
                robot.display(),
                model.nj()
            ),
        )
        .in_file(path));
    }
    Ok(model)
}
