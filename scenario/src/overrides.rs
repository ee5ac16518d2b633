//! Command-line overrides of a scenario file (`--impair`, `--duration`): applied on top of the
//! file, and validated so that an error names the flag that caused it, not the file.

use crate::{ScenarioError, ScenarioFile, Setup};
use std::path::Path;

/// What the command line changes in a scenario.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Overrides {
    /// `--impair CHANNEL:key=value,...`, in order.
    pub impair: Vec<String>,
    /// `--duration S`: simulated time in place of the file's `duration_s`.
    pub duration_s: Option<f64>,
}

impl Overrides {
    pub fn is_empty(&self) -> bool {
        self.impair.is_empty() && self.duration_s.is_none()
    }
}

/// An error of the scenario as changed by `flag`, told as the flag's.
fn blame(flag: String, e: ScenarioError) -> ScenarioError {
    e.blame_flag(flag)
}

impl ScenarioError {
    /// This error, caused by a command-line value: told as `flag`'s, with the key but not the
    /// file (the file as written is valid).
    pub fn blame_flag(self, flag: impl Into<String>) -> ScenarioError {
        let message = match self {
            ScenarioError::Invalid { field, .. } => field.to_string(),
            ScenarioError::Argument { message, .. } => message,
            other => other.to_string(),
        };
        ScenarioError::Argument {
            arg: flag.into(),
            message,
        }
    }
}

impl Setup {
    /// [`Setup::load`] with `overrides` applied on top of the file. The file is validated as
    /// it is first (its errors name the file and key), then after each override (their errors
    /// name the flag and its value).
    pub fn load_with_overrides(
        path: impl AsRef<Path>,
        overrides: &Overrides,
    ) -> Result<Setup, ScenarioError> {
        let path = path.as_ref();
        let setup = Setup::load(path)?;
        if overrides.is_empty() {
            return Ok(setup);
        }
        let mut file: ScenarioFile = setup.file;
        for arg in &overrides.impair {
            let flag = format!("--impair {arg}");
            file.channels
                .apply_override(arg)
                .map_err(|message| ScenarioError::Argument {
                    arg: flag.clone(),
                    message,
                })?;
            Setup::new(file.clone(), path).map_err(|e| blame(flag, e))?;
        }
        if let Some(d) = overrides.duration_s {
            file.duration_s = d;
        }
        Setup::new(file, path).map_err(|e| {
            blame(
                overrides
                    .duration_s
                    .map_or_else(|| "--impair".to_string(), |d| format!("--duration {d}")),
                e,
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn paper() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity_printed.toml")
    }

    #[test]
    fn errors_of_an_override_name_the_flag_not_the_file() {
        let bad = |o: Overrides| match Setup::load_with_overrides(paper(), &o) {
            Ok(_) => panic!("{o:?} accepted"),
            Err(e) => e.to_string(),
        };
        let e = bad(Overrides {
            impair: vec!["base:delay_s=-1".into()],
            duration_s: None,
        });
        assert!(e.starts_with("--impair base:delay_s=-1: `channels."), "{e}");
        assert!(!e.contains("paper_passivity_printed.toml"), "{e}");
        let e = bad(Overrides {
            impair: vec![],
            duration_s: Some(-3.0),
        });
        assert!(e.starts_with("--duration -3: `duration_s`"), "{e}");
        let ok = Setup::load_with_overrides(
            paper(),
            &Overrides {
                impair: vec!["base:delay_s=0.01".into()],
                duration_s: Some(2.0),
            },
        )
        .expect("valid");
        assert_eq!(ok.ticks, 2000);
        assert_eq!(ok.file.channels.base_to_plant.delay_s, 0.01);
    }
}
