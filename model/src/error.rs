use std::path::PathBuf;

/// Why a robot description could not be turned into a [`crate::Model`].
///
/// Every variant names the file (when there is one) and the URDF element at fault.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{path}: cannot read URDF: {message}")]
    Read { path: PathBuf, message: String },
    #[error("{path}: no root link (every link is the child of some joint)")]
    NoRoot { path: PathBuf },
    #[error("{path}: more than one root link ({roots}); exactly one floating base is needed")]
    MultipleRoots { path: PathBuf, roots: String },
    #[error(
        "{path}: link `{link}` is the child of more than one joint (closed loops are not supported)"
    )]
    MultipleParents { path: PathBuf, link: String },
    #[error("{path}: joint `{joint}` names link `{link}`, which does not exist")]
    UnknownLink {
        path: PathBuf,
        joint: String,
        link: String,
    },
    #[error(
        "{path}: joint `{joint}` has type `{kind}`; only revolute, continuous, prismatic and fixed joints are supported below the floating base"
    )]
    UnsupportedJoint {
        path: PathBuf,
        joint: String,
        kind: String,
    },
    #[error("{path}: joint `{joint}`: axis must be a non-zero finite vector, got {axis:?}")]
    BadAxis {
        path: PathBuf,
        joint: String,
        axis: [f64; 3],
    },
    #[error("{path}: {element} `{name}`: {what}")]
    BadValue {
        path: PathBuf,
        element: &'static str,
        name: String,
        what: String,
    },
    #[error("{path}: link `{link}` is not connected to the root `{root}`")]
    Disconnected {
        path: PathBuf,
        link: String,
        root: String,
    },
    #[error(
        "{path}: the floating base `{link}` (with the links fixed to it) must have positive mass"
    )]
    MasslessBase { path: PathBuf, link: String },
    #[error("{path}: end-effector link `{link}` not found")]
    UnknownEndEffector { path: PathBuf, link: String },
    #[error(
        "{path}: cannot choose the end effector: the tree has several leaf links ({leaves}); name one"
    )]
    AmbiguousEndEffector { path: PathBuf, leaves: String },
}
