//! `launcher campaign run FILE [--jobs N] [--shard K/M] [--out DIR]`: the runs of the campaign
//! (or of one shard: the runs `i` with `i % M == K`) on `N` threads, in process and without
//! recording (`sim::summarize`), each finished run appended to the results file and synced
//! before the next is counted; a start on an existing file runs only what it lacks.
//!
//! SIGINT/SIGTERM: no new run starts, the runs in flight finish and are written, the exit
//! status is 128 + the signal. SIGKILL: the file holds every run finished until then, whole.

use anyhow::{Context, Result, bail};
use campaign::{Campaign, Header, ResultsFile, Row, Shard, row_of};
use indicatif::{ProgressBar, ProgressStyle};
use runtime::signals;
use runtime::usage::UsageError;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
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

/// The campaign file's path noted in the output folder, for `campaign report`'s commands.
pub(super) const CAMPAIGN_NOTE: &str = "campaign.txt";

fn all_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Counts kept while the runs go, for the bar and the lines.
struct Tally {
    done: AtomicU64,
    converged: AtomicU64,
}

impl Tally {
    fn add(&self, r: &Row) {
        self.done.fetch_add(1, Ordering::Relaxed);
        if r.verdict == "converged" {
            self.converged.fetch_add(1, Ordering::Relaxed);
        }
    }

    fn text(&self) -> String {
        let (d, c) = (
            self.done.load(Ordering::Relaxed),
            self.converged.load(Ordering::Relaxed),
        );
        if d == 0 {
            return "converged: none done yet".into();
        }
        format!("converged {c}/{d} ({:.1} %)", 100.0 * c as f64 / d as f64)
    }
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
    note_campaign(&out, &a.file)?;
    let path = out.join(campaign::results_file::file_name(shard));
    let header = Header::of(&c, shard);
    let (file, finished) = ResultsFile::open(&path, &header)?;
    let tally = Tally {
        done: AtomicU64::new(0),
        converged: AtomicU64::new(0),
    };
    finished.iter().for_each(|r| tally.add(r));
    let done: std::collections::HashSet<u64> = finished.iter().map(|r| r.run).collect();
    let todo: Vec<u64> = (0..c.file.runs)
        .filter(|&i| shard.is_none_or(|s| s.contains(i)) && !done.contains(&i))
        .collect();
    let total = done.len() + todo.len();
    tracing::info!(
        "campaign {}: {} runs{}, {} done before, {} to run on {jobs} threads, into {}",
        c.file.name,
        total,
        shard.map_or(String::new(), |s| format!(
            " (shard {}/{})",
            s.index, s.count
        )),
        done.len(),
        todo.len(),
        path.display()
    );
    signals::install().context("installing the SIGINT/SIGTERM handler")?;
    let terminal = std::io::stderr().is_terminal();
    let bar = progress_bar(total as u64, done.len() as u64, terminal);
    let file = Mutex::new(file);
    let next = AtomicUsize::new(0);
    let busy = AtomicUsize::new(jobs);
    let failure: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let start = Instant::now();
    let ran = AtomicU64::new(0);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                while !signals::stopped() && failure.lock().is_ok_and(|f| f.is_none()) {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&i) = todo.get(k) else { break };
                    match one_run(&c, i).and_then(|row| {
                        let mut f = file
                            .lock()
                            .map_err(|_| anyhow::anyhow!("results file lock poisoned"))?;
                        f.append(&row)?;
                        Ok(row)
                    }) {
                        Ok(row) => {
                            tally.add(&row);
                            ran.fetch_add(1, Ordering::Relaxed);
                            bar.set_message(tally.text());
                            bar.inc(1);
                        }
                        Err(e) => {
                            if let Ok(mut f) = failure.lock() {
                                f.get_or_insert(e);
                            }
                        }
                    }
                }
                busy.fetch_sub(1, Ordering::Relaxed);
            });
        }
        if !terminal {
            progress_lines(&busy, &tally, total as u64, &ran, todo.len() as u64, start);
        }
    });
    runtime::progress::clear(&bar);
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e.context(format!(
            "campaign {}: a run failed; the finished runs are in {}",
            c.file.name,
            path.display()
        )));
    }
    let finished_now = tally.done.load(Ordering::Relaxed);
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

/// Run `i`: drawn, simulated in process without recording, judged.
fn one_run(c: &Campaign, i: u64) -> Result<Row> {
    let r = c.run_scenario(i)?;
    let start = Instant::now();
    let s = sim::summarize(&r.setup);
    let wall = start.elapsed().as_secs_f64();
    Ok(row_of(i, r.values, r.redraws, &s, r.setup.verdict(), wall))
}

/// `DIR/campaign.txt`: the campaign file as given (written once, atomically).
fn note_campaign(out: &Path, file: &Path) -> Result<()> {
    let note = out.join(CAMPAIGN_NOTE);
    if note.exists() {
        return Ok(());
    }
    let tmp = out.join(format!("{CAMPAIGN_NOTE}.{}", std::process::id()));
    std::fs::write(&tmp, format!("{}\n", file.display()))
        .and_then(|()| std::fs::rename(&tmp, &note))
        .with_context(|| format!("{}: cannot write", note.display()))
}

fn progress_bar(total: u64, done: u64, terminal: bool) -> ProgressBar {
    if !terminal {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_position(done);
    bar.reset_eta();
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {msg}, {elapsed} elapsed, about {eta} left",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    runtime::progress::show(&bar);
    bar
}

/// Without a terminal: a line every few seconds with the counts, the success rate and the
/// time left at the rate of this session's runs.
fn progress_lines(
    busy: &AtomicUsize,
    tally: &Tally,
    total: u64,
    ran: &AtomicU64,
    todo: u64,
    start: Instant,
) {
    let mut last = Instant::now();
    while busy.load(Ordering::Relaxed) > 0 {
        std::thread::sleep(Duration::from_millis(50));
        if last.elapsed() >= PROGRESS_LINE_EVERY {
            last = Instant::now();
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
                tally.done.load(Ordering::Relaxed),
                tally.text()
            );
        }
    }
}
