use std::path::PathBuf;

/// Why no scenario was written. Every variant names the command-line argument or the file at
/// fault, so that `launcher init` can say it and exit non-zero.
#[derive(Debug, thiserror::Error)]
pub enum InitError {
    /// A value of an argument that cannot describe a robot (`--base-mass -1`).
    #[error("{arg}: {message}")]
    Argument { arg: String, message: String },
    /// The robot (or base) could not be loaded; the model's error names the URDF.
    #[error("{arg}: {error}")]
    Robot {
        arg: String,
        error: Box<model::ModelError>,
    },
    /// No start pose with a regular operational-space inertia was found.
    #[error("no start pose found: {0}")]
    StartPose(String),
    /// The scenario as written does not load; a defect of this crate, told with the file.
    #[error("the scenario written to {path} does not load: {error}")]
    Scenario {
        path: PathBuf,
        error: Box<scenario::ScenarioError>,
    },
    #[error("{path}: cannot write the scenario: {message}")]
    Write { path: PathBuf, message: String },
}

impl InitError {
    pub(crate) fn argument(arg: impl Into<String>, message: impl Into<String>) -> Self {
        InitError::Argument {
            arg: arg.into(),
            message: message.into(),
        }
    }
}
