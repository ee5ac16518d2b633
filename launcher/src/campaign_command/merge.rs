//! `launcher campaign merge DIR`: the shards' files joined into `DIR/results.jsonl`.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The shard files in `dir` (`results-K-of-M.jsonl`), by name.
pub(super) fn shard_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot read the folder", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                n.starts_with("results-") && n.contains("-of-") && n.ends_with(".jsonl")
            })
        })
        .collect();
    v.sort();
    Ok(v)
}

pub(super) fn merge(dir: &Path, force: bool) -> Result<ExitCode> {
    let out = dir.join(campaign::results_file::file_name(None));
    if out.exists() && !force {
        bail!(runtime::usage::UsageError(format!(
            "{}: exists; --force replaces it",
            out.display()
        )));
    }
    let shards = shard_files(dir)?;
    let (header, rows) = campaign::results_file::merge(&shards)?;
    campaign::results_file::write_all(&out, &header, &rows)?;
    eprintln!(
        "launcher: {} shards, {} runs merged into {}",
        shards.len(),
        rows.len(),
        out.display()
    );
    println!("{}", out.display());
    Ok(ExitCode::SUCCESS)
}
