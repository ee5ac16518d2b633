//! The end-effector frame `x_m` of eq. (2): the link the options name, or the tree's only leaf.

use super::document::Robot;
use super::tree::Tree;
use crate::{Frame, ModelError};
use std::path::Path;

/// Index into `frames` of the end effector: `ee_link` if given, else the only leaf link among
/// those the walk `visited`.
pub(super) fn end_effector_frame(
    robot: &Robot,
    tree: &Tree,
    visited: &[bool],
    frames: &[Frame],
    ee_link: Option<&String>,
    path: &Path,
) -> Result<usize, ModelError> {
    if let Some(name) = ee_link {
        return frames.iter().position(|f| &f.name == name).ok_or_else(|| {
            ModelError::UnknownEndEffector {
                path: path.to_path_buf(),
                link: name.clone(),
            }
        });
    }
    let leaves: Vec<&str> = (0..robot.links.len())
        .filter(|&i| visited[i] && tree.children[i].is_empty())
        .map(|i| robot.links[i].name.as_str())
        .collect();
    match leaves.as_slice() {
        [one] => Ok(frames.iter().position(|f| f.name == *one).unwrap_or(0)),
        _ => Err(ModelError::AmbiguousEndEffector {
            path: path.to_path_buf(),
            leaves: leaves.join(", "),
        }),
    }
}
