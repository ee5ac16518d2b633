//! The robot `launcher init` writes a scenario for, loaded as the scenario will load it: the
//! URDF alone when its root link is the floating base, or the arm composed with the base at a
//! mount pose (`model::Model::from_composition`, the `[mount]` table).

use crate::{BaseInput, InitError};
use model::{BaseSpec, Model, ModelOptions, MountPose};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// Where the robot comes from.
#[derive(Clone, Debug)]
pub struct RobotSource {
    /// The arm's URDF, or the whole robot's when `base` is [`BaseInput::InUrdf`].
    pub urdf: PathBuf,
    /// The end-effector link (`--ee`).
    pub ee_link: String,
    pub base: BaseInput,
    /// The arm's root link in the base frame (composition only).
    pub mount: MountPose,
    /// Links whose inertia is loaded although no rigid body has it (`accept_nonphysical_inertia`).
    pub accept_nonphysical_inertia: Vec<String>,
    /// Joints held at zero and merged as fixed ones (`locked_joints`, `--lock-joint`).
    pub locked_joints: Vec<String>,
}

/// The base as the dynamics see it: body 0 of the model, the base with every link fixed to it
/// (for a composition, the arm's root link too), about its centre of mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseBody {
    pub mass_kg: f64,
    /// Diagonal of the inertia about the centre of mass in the base frame's axes (kg m^2).
    pub inertia_kgm2: [f64; 3],
}

impl RobotSource {
    /// Loads the model; a missing file or link is told with the argument that named it.
    pub fn load(&self) -> Result<Model, InitError> {
        self.base.check()?;
        exists("ROBOT", &self.urdf)?;
        if let BaseInput::Urdf { path, .. } = &self.base {
            exists("--base-urdf", path)?;
        }
        let options = ModelOptions {
            ee_link: Some(self.ee_link.clone()),
            accept_nonphysical_inertia: self.accept_nonphysical_inertia.clone(),
            locked_joints: self
                .locked_joints
                .iter()
                .map(|j| (j.clone(), 0.0))
                .collect(),
            ..Default::default()
        };
        let spec = match &self.base {
            BaseInput::InUrdf => None,
            BaseInput::Body {
                mass_kg,
                inertia_kgm2: [ixx, iyy, izz],
                com_m,
            } => Some(BaseSpec::Body {
                mass_kg: *mass_kg,
                inertia_kgm2: [*ixx, 0.0, 0.0, *iyy, 0.0, *izz],
                com_m: *com_m,
            }),
            BaseInput::Urdf { path, link } => Some(BaseSpec::Urdf {
                path: path.clone(),
                link: link.clone(),
            }),
        };
        let model = match &spec {
            None => Model::from_urdf_file(&self.urdf, &options),
            Some(base) => Model::from_composition(base, &self.urdf, &self.mount, &options),
        };
        let model = model.map_err(|error| {
            let arg = match &error {
                model::ModelError::UnknownEndEffector { .. } => format!("--ee {}", self.ee_link),
                _ => "ROBOT".to_string(),
            };
            InitError::Robot {
                arg,
                error: Box::new(error),
            }
        })?;
        if !(1..=messages_capacity()).contains(&model.nj()) {
            return Err(InitError::argument(
                "ROBOT",
                format!(
                    "{} has {} actuated joints; the stack's messages carry 1 to {}",
                    self.urdf.display(),
                    model.nj(),
                    messages_capacity()
                ),
            ));
        }
        Ok(model)
    }
}

/// The joint capacity of the messages, as the scenario loader checks it.
fn messages_capacity() -> usize {
    messages::MAX_JOINTS
}

fn exists(arg: &str, path: &Path) -> Result<(), InitError> {
    if path.is_file() {
        Ok(())
    } else {
        Err(InitError::argument(
            format!("{arg} {}", path.display()),
            "no such file",
        ))
    }
}

/// Body 0 of `model`: mass and the diagonal of its inertia about its centre of mass.
pub fn base_body(model: &Model) -> BaseBody {
    let inertia = &model.bodies[0].inertia;
    let i_c = inertia.inertia_at_com();
    BaseBody {
        mass_kg: inertia.mass,
        inertia_kgm2: Vector3::from(i_c.diagonal()).into(),
    }
}
