//! `launcher report DIR`: the figures of a recording drawn again.

use anyhow::Result;
use runtime::usage::UsageError;
use std::process::ExitCode;

/// `launcher report DIR`: the figures again, titled from the run's `summary.json` when there
/// is one.
pub fn run(dir: &std::path::Path) -> Result<ExitCode> {
    let csv = dir.join(report::RECORDING_FILE);
    if !dir.is_dir() {
        return Err(UsageError(format!(
            "{}: no such folder; `launcher sim` or `launcher run` write one (--out DIR)",
            dir.display()
        ))
        .into());
    }
    if !csv.is_file() {
        return Err(UsageError(format!(
            "{}: no {} in this folder; `launcher sim` or `launcher run` write one (--out DIR)",
            dir.display(),
            report::RECORDING_FILE
        ))
        .into());
    }
    let title = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .map(|v| sim::figure_title(&v))
        .unwrap_or_default();
    let mut written = report::render_run_titled(dir, &title)?;
    written.extend(report::render_tracking_titled(dir, &title)?);
    for p in written {
        println!("{}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}
