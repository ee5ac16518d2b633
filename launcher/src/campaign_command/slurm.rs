//! `launcher campaign slurm FILE --tasks M`: the scripts of a Slurm job array of M tasks and of
//! its merge job (`campaign::SlurmScripts`) written, and with `--submit` submitted, the merge
//! job to start after every task ended well (`--dependency=afterok`). The scripts name the
//! launcher, the campaign and the output folder by absolute path: on a cluster all three must
//! be on a file system every node sees (docs/campaigns.md, "On a cluster").

use anyhow::{Context, Result, bail};
use runtime::usage::UsageError;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

#[derive(Clone, Debug, clap::Args)]
pub struct SlurmArgs {
    pub file: PathBuf,
    /// Array tasks (shards).
    #[arg(long)]
    pub tasks: u64,
    /// Output folder (results, scripts, Slurm logs); default out/campaign-<name>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Threads per task (`--cpus-per-task` and `campaign run --jobs`).
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: u32,
    /// Slurm partition; default the cluster's.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task (sbatch `--time`, e.g. 02:00:00); default the partition's.
    #[arg(long)]
    pub time: Option<String>,
    /// The launcher the tasks run; default this one.
    #[arg(long)]
    pub launcher: Option<PathBuf>,
    /// Submit the array and the merge job (`sbatch`), printing their job ids.
    #[arg(long)]
    pub submit: bool,
}

fn absolute(p: &Path) -> Result<PathBuf> {
    std::fs::canonicalize(p).with_context(|| format!("{}: cannot resolve", p.display()))
}

pub(super) fn slurm(a: &SlurmArgs) -> Result<ExitCode> {
    let c = super::load(&a.file)?;
    if a.tasks == 0 || a.tasks > c.file.runs {
        bail!(UsageError(format!(
            "--tasks {}: between 1 and the campaign's {} runs",
            a.tasks, c.file.runs
        )));
    }
    if a.cpus_per_task == 0 {
        bail!(UsageError("--cpus-per-task 0: at least 1".into()));
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("campaign-{}", c.file.name)));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("--out {}: cannot create the folder", out.display()))?;
    let out = absolute(&out)?;
    let file = absolute(&a.file)?;
    let launcher = match &a.launcher {
        Some(l) => absolute(l)?,
        None => std::env::current_exe().context("finding this launcher")?,
    };
    let scripts = campaign::SlurmScripts {
        name: &c.file.name,
        runs: c.file.runs,
        tasks: a.tasks,
        cpus_per_task: a.cpus_per_task,
        partition: a.partition.as_deref(),
        time: a.time.as_deref(),
        launcher: &launcher,
        file: &file,
        out: &out,
    };
    let (array, merge) = (scripts.array(), scripts.merge());
    let array_path = out.join("campaign.sbatch");
    let merge_path = out.join("merge.sbatch");
    for (p, text) in [(&array_path, &array), (&merge_path, &merge)] {
        std::fs::write(p, text).with_context(|| format!("{}: cannot write", p.display()))?;
    }
    println!("{}\n{}", array_path.display(), merge_path.display());
    if !a.submit {
        eprintln!(
            "launcher: submit with: id=$(sbatch --parsable {}) && sbatch --dependency=afterok:${{id%%;*}} {}",
            array_path.display(),
            merge_path.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let array_id = sbatch(&[], &array_path)?;
    let merge_id = sbatch(&[format!("--dependency=afterok:{array_id}")], &merge_path)?;
    println!("array job {array_id}\nmerge job {merge_id}");
    eprintln!(
        "launcher: submitted array job {array_id} ({} tasks) and merge job {merge_id}; results in {}",
        a.tasks,
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `sbatch --parsable [args] script`: the job id (without a `;cluster` suffix).
fn sbatch(args: &[String], script: &Path) -> Result<String> {
    let o = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .context("running sbatch (is Slurm installed and on PATH?)")?;
    if !o.status.success() {
        bail!(
            "sbatch {}: {}{}",
            script.display(),
            o.status,
            String::from_utf8_lossy(&o.stderr).trim()
        );
    }
    let id = String::from_utf8_lossy(&o.stdout);
    let id = id.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() {
        bail!("sbatch {}: printed no job id", script.display());
    }
    Ok(id)
}
