//! The workers of a campaign or a sweep: `jobs` threads taking the next task from a shared
//! counter until every task is taken or `go` says stop (the tasks in flight finish, no new one
//! starts), while the calling thread watches them (the command line's progress).

use std::sync::atomic::{AtomicUsize, Ordering};

/// The workers, as the watcher sees them.
pub struct Workers {
    busy: AtomicUsize,
}

impl Workers {
    /// Whether a worker is still taking tasks.
    pub fn busy(&self) -> bool {
        self.busy.load(Ordering::Relaxed) > 0
    }
}

/// Runs `work(t)` for the tasks `t` in `0..tasks` on `jobs` threads, each thread asking `go()`
/// before it takes a task; `watch` runs on the calling thread meanwhile. Returns when every
/// thread has ended.
pub fn run_pool(
    tasks: usize,
    jobs: usize,
    go: impl Fn() -> bool + Sync,
    work: impl Fn(usize) + Sync,
    watch: impl FnOnce(&Workers),
) {
    let next = AtomicUsize::new(0);
    let workers = Workers {
        busy: AtomicUsize::new(jobs),
    };
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                while go() {
                    let t = next.fetch_add(1, Ordering::Relaxed);
                    if t >= tasks {
                        break;
                    }
                    work(t);
                }
                workers.busy.fetch_sub(1, Ordering::Relaxed);
            });
        }
        watch(&workers);
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn every_task_runs_once_and_a_stop_starts_no_new_one() {
        let seen = Mutex::new(vec![0u32; 50]);
        run_pool(50, 3, || true, |t| seen.lock().unwrap()[t] += 1, |_| {});
        assert!(seen.lock().unwrap().iter().all(|&n| n == 1));
        let taken = AtomicUsize::new(0);
        run_pool(
            50,
            2,
            || taken.load(Ordering::Relaxed) < 5,
            |_| {
                taken.fetch_add(1, Ordering::Relaxed);
            },
            |w| while w.busy() {},
        );
        // Each thread may have taken one task past the fifth before it asked again.
        let n = taken.load(Ordering::Relaxed);
        assert!((5..=6).contains(&n), "{n}");
    }
}
