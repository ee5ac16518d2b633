//! `launcher campaign merge DIR`: the shards' files joined into `DIR/results.jsonl`.

use anyhow::{Result, bail};
use std::path::Path;
use std::process::ExitCode;

pub(super) fn merge(dir: &Path, force: bool) -> Result<ExitCode> {
    let out = dir.join(campaign::results_file::file_name(None));
    if out.exists() && !force {
        bail!(runtime::usage::UsageError(format!(
            "{}: exists; --force replaces it",
            out.display()
        )));
    }
    let shards = campaign::results_dir::shard_files(dir)?;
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
