//! `launcher campaign report DIR` (to be written).
use anyhow::Result;
use std::path::Path;
use std::process::ExitCode;
pub(super) fn report(_dir: &Path, _campaign: Option<&Path>) -> Result<ExitCode> {
    anyhow::bail!("campaign report: not written yet")
}
