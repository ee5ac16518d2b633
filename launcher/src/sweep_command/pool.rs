//! The sweep's workers: `jobs` threads taking the next run from a shared counter until every
//! run is done or a signal comes (the runs in flight finish, no new one starts), with the
//! progress on the bar, or as a line every few seconds when stderr is not a terminal.

use anyhow::Result;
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
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let busy = AtomicUsize::new(jobs);
    let results: Mutex<Vec<Option<Result<T>>>> = Mutex::new((0..runs).map(|_| None).collect());
    let start = Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                // After a signal the cells in flight finish and no new one starts.
                while !signals::stopped() {
                    let t = next.fetch_add(1, Ordering::Relaxed);
                    if t >= runs {
                        break;
                    }
                    let r = work(t);
                    if let Ok(mut v) = results.lock() {
                        v[t] = Some(r);
                    }
                    done.fetch_add(1, Ordering::Relaxed);
                    bar.inc(1);
                }
                busy.fetch_sub(1, Ordering::Relaxed);
            });
        }
        if lines {
            progress_lines(&busy, &done, runs, start);
        }
    });
    results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a sweep worker panicked"))
}

/// Without a terminal: a progress line every few seconds until no worker is busy.
fn progress_lines(busy: &AtomicUsize, done: &AtomicUsize, runs: usize, start: Instant) {
    let mut last = Instant::now();
    while busy.load(Ordering::Relaxed) > 0 {
        std::thread::sleep(Duration::from_millis(50));
        if last.elapsed() >= PROGRESS_LINE_EVERY {
            last = Instant::now();
            tracing::info!(
                "sweep: {}/{runs} runs, {:.0} s elapsed",
                done.load(Ordering::Relaxed),
                start.elapsed().as_secs_f64()
            );
        }
    }
}
