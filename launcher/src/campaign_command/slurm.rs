//! `launcher campaign slurm` (to be written).
use anyhow::Result;
use std::process::ExitCode;
#[derive(Clone, Debug, clap::Args)]
pub struct SlurmArgs {
    pub file: std::path::PathBuf,
}
pub(super) fn slurm(_a: &SlurmArgs) -> Result<ExitCode> {
    anyhow::bail!("campaign slurm: not written yet")
}
