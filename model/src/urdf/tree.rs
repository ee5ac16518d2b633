//! The link tree of a URDF: links by name, each link's child joints, the one root, and the
//! floating base (the root, or the child of a `world` root's single floating joint).

use super::document::{JointType, Robot};
use crate::ModelError;
use std::collections::HashMap;
use std::path::Path;

/// Links and joints of a URDF as a tree, by index into `robot.links` / `robot.joints`.
pub(super) struct Tree<'a> {
    pub link_index: HashMap<&'a str, usize>,
    /// The joints whose parent is each link, in file order.
    pub children: Vec<Vec<usize>>,
    /// The link that is no joint's child.
    pub root: usize,
    /// The floating base: `root`, or the child of a `world` root's floating joint.
    pub base_link: usize,
}

impl<'a> Tree<'a> {
    /// The tree of `robot` (read from `path`, for errors): every link named once, every joint
    /// between known links, each link the child of at most one joint, one root.
    pub fn of(robot: &'a Robot, path: &Path) -> Result<Self, ModelError> {
        let link_index = index_links(robot, path)?;
        let (parent_joint, children) = connect(robot, &link_index, path)?;
        let root = single_root(robot, &parent_joint, path)?;
        // A `world` root with a single floating joint to the real base.
        let base_link = match children[root].as_slice() {
            [j] if robot.joints[*j].kind == JointType::Floating => {
                link_index[robot.joints[*j].child.as_str()]
            }
            _ => root,
        };
        Ok(Self {
            link_index,
            children,
            root,
            base_link,
        })
    }
}

fn index_links<'a>(robot: &'a Robot, path: &Path) -> Result<HashMap<&'a str, usize>, ModelError> {
    let mut link_index = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(super::bad(path, "link", &l.name, "defined twice"));
        }
    }
    Ok(link_index)
}

/// Each link's parent joint and child joints.
type Links = (Vec<Option<usize>>, Vec<Vec<usize>>);

fn connect(
    robot: &Robot,
    link_index: &HashMap<&str, usize>,
    path: &Path,
) -> Result<Links, ModelError> {
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        let lookup = |name: &str| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| ModelError::UnknownLink {
                    path: path.to_path_buf(),
                    joint: joint.name.clone(),
                    link: name.to_string(),
                })
        };
        let p = lookup(&joint.parent)?;
        let c = lookup(&joint.child)?;
        if parent_joint[c].replace(j).is_some() {
            return Err(ModelError::MultipleParents {
                path: path.to_path_buf(),
                link: joint.child.clone(),
            });
        }
        children[p].push(j);
    }
    Ok((parent_joint, children))
}

fn single_root(
    robot: &Robot,
    parent_joint: &[Option<usize>],
    path: &Path,
) -> Result<usize, ModelError> {
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    match roots.as_slice() {
        [] => Err(ModelError::NoRoot {
            path: path.to_path_buf(),
        }),
        [r] => Ok(*r),
        many => Err(ModelError::MultipleRoots {
            path: path.to_path_buf(),
            roots: many
                .iter()
                .map(|&i| robot.links[i].name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}
