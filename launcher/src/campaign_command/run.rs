//! `launcher campaign run FILE [--jobs N] [--shard K/M] [--out DIR]`: the runs of the campaign
//! (or of one shard: the runs `i` with `i % M == K`) on `N` threads (`campaign::Resume`: in
//! process, without recording, each finished run appended to the results file and synced
//! before the next is counted; a start on an existing file runs only what it lacks), with
//! their progress.
//!
//! SIGINT/SIGTERM: no new run starts, the runs in flight finish and are written, the exit
//! status is 128 + the signal. SIGKILL: the file holds every run finished until then, whole.

use anyhow::{Context, Result, bail};
use campaign::pool::Workers;
use campaign::{Resume, Shard, Tally};
use runtime::signals;
use runtime::usage::UsageError;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Progress lines this often when stderr is not a terminal.
const PROGRESS_LINE_EVERY: Duration = Duration::from_secs(10);

#[derive(Clone, Debug, clap::Args)]
pub struct RunArgs {
    pub file: PathBuf,
    /// Worker threads; default all cores.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run shard K of M (0 <= K < M): the runs i with i % M == K, into results-K-of-M.jsonl.
    #[arg(long)]
    pub shard: Option<String>,
    /// Output folder; default out/campaign-<name>. Resuming: the same command again.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn all_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

pub(super) fn run(a: &RunArgs) -> Result<ExitCode> {
    let c = super::load(&a.file)?;
    let shard = a
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()
        .map_err(|e| UsageError(format!("--shard {e}")))?;
    if a.jobs == Some(0) {
        bail!(UsageError("--jobs 0: at least 1".into()));
    }
    let jobs = a.jobs.unwrap_or_else(all_cores);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("campaign-{}", c.file.name)));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("--out {}: cannot create the folder", out.display()))?;
    campaign::results_dir::note_campaign(&out, &a.file)?;
    let path = out.join(campaign::results_file::file_name(shard));
    let resume = Resume::open(&c, shard, &path)?;
    let tally = Tally::default();
    resume.finished.iter().for_each(|r| tally.add(r));
    let done = resume.finished.len();
    let todo = resume.todo.len();
    let total = done + todo;
    tracing::info!(
        "campaign {}: {} runs{}, {} done before, {} to run on {jobs} threads, into {}",
        c.file.name,
        total,
        shard.map_or(String::new(), |s| format!(
            " (shard {}/{})",
            s.index, s.count
        )),
        done,
        todo,
        path.display()
    );
    signals::install().context("installing the SIGINT/SIGTERM handler")?;
    let terminal = std::io::stderr().is_terminal();
    let bar = runtime::progress::count_bar(
        total as u64,
        done as u64,
        "{bar:40} {pos}/{len} runs, {msg}, {elapsed} elapsed, about {eta} left",
        terminal,
    );
    let start = Instant::now();
    let ran = AtomicU64::new(0);
    let result = resume.run(
        &c,
        jobs,
        || !signals::stopped(),
        |row| {
            tally.add(row);
            ran.fetch_add(1, Ordering::Relaxed);
            bar.set_message(tally.text());
            bar.inc(1);
        },
        |workers| {
            if !terminal {
                progress_lines(workers, &tally, total as u64, &ran, todo as u64, start);
            }
        },
    );
    runtime::progress::clear(&bar);
    if let Err(e) = result {
        return Err(anyhow::Error::new(e).context(format!(
            "campaign {}: a run failed; the finished runs are in {}",
            c.file.name,
            path.display()
        )));
    }
    let finished_now = tally.done();
    eprintln!(
        "launcher: campaign {}: {finished_now} of {total} runs done, {}; {:.1} s; results in {}",
        c.file.name,
        tally.text(),
        start.elapsed().as_secs_f64(),
        path.display()
    );
    println!("{}", path.display());
    Ok(match signals::received() {
        Some(sig) if (finished_now as usize) < total => {
            tracing::warn!("interrupted: the same command resumes the campaign");
            ExitCode::from((128 + sig.clamp(1, 127)) as u8)
        }
        _ => ExitCode::SUCCESS,
    })
}

/// Without a terminal: a line every few seconds with the counts, the success rate and the
/// time left at the rate of this session's runs.
fn progress_lines(
    workers: &Workers,
    tally: &Tally,
    total: u64,
    ran: &AtomicU64,
    todo: u64,
    start: Instant,
) {
    runtime::progress::lines_while(
        || workers.busy(),
        PROGRESS_LINE_EVERY,
        || {
            let n = ran.load(Ordering::Relaxed);
            let t = start.elapsed().as_secs_f64();
            let eta = if n > 0 {
                format!(
                    "about {:.0} s left",
                    t / n as f64 * (todo - n.min(todo)) as f64
                )
            } else {
                "time left not known yet".into()
            };
            tracing::info!(
                "campaign: {}/{total} runs, {}, {t:.0} s elapsed, {eta}",
                tally.done(),
                tally.text()
            );
        },
    );
}
