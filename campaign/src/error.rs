use std::path::PathBuf;

/// A campaign that cannot be run, or a results file that cannot be used; every variant names
/// the file and, where there is one, the key.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    #[error("{path}: cannot read: {message}")]
    Read { path: PathBuf, message: String },
    #[error("{path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}: `{key}`: {reason}")]
    Invalid {
        path: PathBuf,
        key: String,
        reason: String,
    },
    /// The base scenario, or a run's scenario as drawn.
    #[error("{context}: {error}")]
    Scenario {
        context: String,
        error: Box<scenario::ScenarioError>,
    },
    #[error("{path}: {message}")]
    Results { path: PathBuf, message: String },
    #[error("{path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
}

impl CampaignError {
    pub(crate) fn invalid(
        path: &std::path::Path,
        key: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        CampaignError::Invalid {
            path: path.to_path_buf(),
            key: key.into(),
            reason: reason.into(),
        }
    }
}
