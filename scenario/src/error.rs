use std::path::{Path, PathBuf};

/// A scenario that cannot be run; every variant names the file and, where there is one, the
/// key.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{path}: cannot read: {message}")]
    Read { path: PathBuf, message: String },
    #[error("{path}: {message}")]
    Parse { path: PathBuf, message: String },
    /// The field is part of the message, not a `source`: a reporter that prints the chain
    /// (anyhow's `{:#}`) would print it twice.
    #[error("{path}: {field}")]
    Invalid { path: PathBuf, field: FieldError },
    #[error("{arg}: {message}")]
    Argument { arg: String, message: String },
    /// The model's error is part of the message, not a `source`, for the same reason.
    #[error("{path}: `robot`: {error}")]
    Robot {
        path: PathBuf,
        error: model::ModelError,
    },
}

/// A refused value of a scenario: its key in the file (`channels.arm_to_plant.delay_s`,
/// `arm.kd[2]`) and why, kept apart so that a table can be prefixed and a flag blamed without
/// reading either back out of a message.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{key}`: {reason}")]
pub struct FieldError {
    pub key: String,
    pub reason: String,
}

impl FieldError {
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            reason: reason.into(),
        }
    }

    /// This error of a field of table `table`: the key becomes `table.key` (or `table` for
    /// an error of the table as a whole).
    pub fn within(self, table: &str) -> Self {
        let key = if self.key.is_empty() {
            table.to_string()
        } else {
            format!("{table}.{}", self.key)
        };
        Self { key, ..self }
    }

    /// This error, found in the scenario file at `path`.
    pub fn in_file(self, path: &Path) -> ScenarioError {
        ScenarioError::Invalid {
            path: path.to_path_buf(),
            field: self,
        }
    }
}

impl From<arm_ctrl::ParamError> for FieldError {
    fn from(e: arm_ctrl::ParamError) -> Self {
        Self::new(e.field, e.problem.to_string())
    }
}

impl From<passivity::PassivityError> for FieldError {
    fn from(e: passivity::PassivityError) -> Self {
        match e {
            passivity::PassivityError::Config { field, problem } => {
                Self::new(field, problem.to_string())
            }
            // Not an error of one field (the observer's inputs): told as the table's.
            other => Self::new("", other.to_string()),
        }
    }
}

impl From<impairment::InvalidImpairment> for FieldError {
    fn from(e: impairment::InvalidImpairment) -> Self {
        Self::new(e.field, e.reason)
    }
}

impl From<plant::InvalidSafeState> for FieldError {
    fn from(e: plant::InvalidSafeState) -> Self {
        Self::new(e.field, e.reason)
    }
}
