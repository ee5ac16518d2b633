//! `launcher campaign show FILE --run I`: run I's scenario, as a file.

use anyhow::{Context, Result};
use std::path::Path;
use std::process::ExitCode;

pub(super) fn show(file: &Path, run: u64, out: Option<&Path>) -> Result<ExitCode> {
    let c = super::load(file)?;
    let r = c.run_scenario(run)?;
    let text = c.run_toml(&r)?;
    match out {
        Some(p) => {
            std::fs::write(p, text)
                .with_context(|| format!("--out {}: cannot write", p.display()))?;
            eprintln!(
                "launcher: run {run} of {} written to {}",
                c.file.name,
                p.display()
            );
        }
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}
