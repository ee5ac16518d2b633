//! The path rule of a scenario's files (`robot`, `mount.base_urdf`): a relative path is
//! relative to the folder of the scenario file, an absolute path is used as it is
//! (`scenario`'s loader, docs/your_robot.md "How a scenario finds its robot").
//!
//! `launcher init` writes what that rule resolves to the URDF it was given: by default the
//! path from the scenario's folder to the URDF, so that the scenario and its robot can be
//! moved together (a repository checked out anywhere); with `--absolute-paths` the canonical
//! absolute path, so that the scenario alone can be copied anywhere on this host.

use crate::InitError;
use std::path::{Component, Path, PathBuf};

/// What to write for `target` in a scenario stored in the folder `scenario_dir` (which must
/// exist). `arg` names the argument that gave `target`, for the errors.
pub fn written_path(
    arg: &str,
    target: &Path,
    scenario_dir: &Path,
    absolute: bool,
) -> Result<PathBuf, InitError> {
    let target = target
        .canonicalize()
        .map_err(|e| InitError::argument(format!("{arg} {}", target.display()), e.to_string()))?;
    if absolute {
        return Ok(target);
    }
    let dir = scenario_dir.canonicalize().map_err(|e| {
        InitError::argument(
            format!("--output {}", scenario_dir.display()),
            format!("the scenario's folder: {e}"),
        )
    })?;
    Ok(relative(&target, &dir))
}

/// `target` as seen from `dir`, both absolute and canonical.
fn relative(target: &Path, dir: &Path) -> PathBuf {
    let t: Vec<Component> = target.components().collect();
    let d: Vec<Component> = dir.components().collect();
    let common = t.iter().zip(&d).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..d.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c.as_os_str());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn up_then_down_from_the_scenario_folder() {
        assert_eq!(
            relative(
                Path::new("/a/robots/ur5.urdf"),
                Path::new("/a/scenarios/robots")
            ),
            PathBuf::from("../../robots/ur5.urdf")
        );
        assert_eq!(
            relative(Path::new("/a/b/arm.urdf"), Path::new("/a/b")),
            PathBuf::from("arm.urdf")
        );
    }

    #[test]
    fn the_written_path_resolves_to_the_file_from_the_scenario_folder() {
        let here = Path::new(env!("CARGO_MANIFEST_DIR"));
        let target = here.join("Cargo.toml");
        let dir = here.join("src");
        let p = written_path("ROBOT", &target, &dir, false).unwrap();
        assert_eq!(p, PathBuf::from("../Cargo.toml"));
        assert_eq!(
            dir.join(&p).canonicalize().unwrap(),
            target.canonicalize().unwrap()
        );
        let a = written_path("ROBOT", &target, &dir, true).unwrap();
        assert!(a.is_absolute());
        let e = written_path("ROBOT", &here.join("nope.urdf"), &dir, false).unwrap_err();
        assert!(e.to_string().starts_with("ROBOT "), "{e}");
    }
}
