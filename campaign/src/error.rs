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
    #[error("{path}: cannot read the folder")]
    ReadDir {
        path: PathBuf,
        #[source]
        error: std::io::Error,
    },
    #[error("{path}: cannot write")]
    Write {
        path: PathBuf,
        #[source]
        error: std::io::Error,
    },
    /// A folder to report on that holds no results: the user's mistake (the command line says
    /// it as bad usage).
    #[error("{dir}: no results.jsonl and no shard files")]
    NoResults { dir: PathBuf },
    /// A report's text (writing into a `String`, which does not fail).
    #[error("formatting the report: {0}")]
    Format(#[from] std::fmt::Error),
    /// A sweep's cell whose scenario cannot be run (the scenario's error, as it says it).
    #[error(transparent)]
    Cell(Box<scenario::ScenarioError>),
    /// A sweep's flags that make no grid (the command line says it as bad usage).
    #[error("{0}")]
    Usage(String),
    /// A sweep's cell that ended in a verdict the map has no colour for.
    #[error("{0}")]
    Verdict(String),
    /// A worker that panicked holding the results file.
    #[error("results file lock poisoned")]
    Poisoned,
    /// A report's figure.
    #[error(transparent)]
    Figure(#[from] report::ReportError),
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
