//! The sweep's runs on the campaign's pool (`campaign::pool`, until every run is done or a
//! signal comes), each result in its place, with the progress on the bar, or as a line every
//! few seconds when stderr is not a terminal.

use anyhow::Result;
use campaign::pool::Workers;
use indicatif::ProgressBar;
use runtime::signals;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Progress lines this often when stderr is not a terminal.
const PROGRESS_LINE_EVERY: Duration = Duration::from_secs(5);

/// Runs `work(t)` for every `t` in `0..runs` on `jobs` threads; each result in its place,
/// `None` for the runs a signal left undone.
pub(super) fn run_all<T: Send>(
    runs: usize,
    jobs: usize,
    bar: &ProgressBar,
    lines: bool,
    work: impl Fn(usize) -> Result<T> + Sync,
) -> Result<Vec<Option<Result<T>>>> {
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<T>>>> = Mutex::new((0..runs).map(|_| None).collect());
    let start = Instant::now();
    // After a signal the cells in flight finish and no new one starts.
    campaign::pool::run_pool(
        runs,
        jobs,
        || !signals::stopped(),
        |t| {
            let r = work(t);
            if let Ok(mut v) = results.lock() {
                v[t] = Some(r);
            }
            done.fetch_add(1, Ordering::Relaxed);
            bar.inc(1);
        },
        |workers| {
            if lines {
                progress_lines(workers, &done, runs, start);
            }
        },
    );
    results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a sweep worker panicked"))
}

/// Without a terminal: a progress line every few seconds until no worker is busy.
fn progress_lines(workers: &Workers, done: &AtomicUsize, runs: usize, start: Instant) {
    runtime::progress::lines_while(
        || workers.busy(),
        PROGRESS_LINE_EVERY,
        || {
            tracing::info!(
                "sweep: {}/{runs} runs, {:.0} s elapsed",
                done.load(Ordering::Relaxed),
                start.elapsed().as_secs_f64()
            )
        },
    );
}
