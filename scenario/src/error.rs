use std::path::PathBuf;

/// A scenario that cannot be run; every variant names the file and, where there is one, the
/// key.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{path}: cannot read: {message}")]
    Read { path: PathBuf, message: String },
    #[error("{path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}: `{key}`: {message}")]
    Invalid {
        path: PathBuf,
        key: String,
        message: String,
    },
    #[error("{arg}: {message}")]
    Argument { arg: String, message: String },
    /// The model's error is part of the message, not a `source`: a reporter that prints the
    /// chain (anyhow's `{:#}`) would print it twice.
    #[error("{path}: `robot`: {error}")]
    Robot {
        path: PathBuf,
        error: model::ModelError,
    },
}
