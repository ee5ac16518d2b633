//! The runs of `campaign run`: those a start finds still to do (a start on an existing results
//! file runs only what it lacks), each drawn, simulated in process without recording
//! (`sim::summarize`), judged, and appended to the results file and synced before the next is
//! counted.

use crate::pool::{Workers, run_pool};
use crate::{Campaign, CampaignError, Header, ResultsFile, Row, Shard, row_of};
use std::collections::HashSet;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

/// What a start finds: the results file opened, the rows it holds, the runs still to do.
pub struct Resume {
    pub file: ResultsFile,
    pub finished: Vec<Row>,
    pub todo: Vec<u64>,
}

impl Resume {
    /// The results file at `path` of the campaign (or of its `shard`), opened or made.
    pub fn open(c: &Campaign, shard: Option<Shard>, path: &Path) -> Result<Resume, CampaignError> {
        let header = Header::of(c, shard);
        let (file, finished) = ResultsFile::open(path, &header)?;
        let done: HashSet<u64> = finished.iter().map(|r| r.run).collect();
        let todo: Vec<u64> = (0..c.file.runs)
            .filter(|&i| shard.is_none_or(|s| s.contains(i)) && !done.contains(&i))
            .collect();
        Ok(Resume {
            file,
            finished,
            todo,
        })
    }

    /// Runs `todo` on `jobs` threads while `go()` says so, each finished row appended before
    /// `on_row` sees it; the first run that fails stops the others (those in flight finish)
    /// and is returned. `watch` runs on the calling thread meanwhile.
    pub fn run(
        self,
        c: &Campaign,
        jobs: usize,
        go: impl Fn() -> bool + Sync,
        on_row: impl Fn(&Row) + Sync,
        watch: impl FnOnce(&Workers),
    ) -> Result<(), CampaignError> {
        let file = Mutex::new(self.file);
        let failure: Mutex<Option<CampaignError>> = Mutex::new(None);
        let todo = &self.todo;
        run_pool(
            todo.len(),
            jobs,
            || go() && failure.lock().is_ok_and(|f| f.is_none()),
            |k| match one_run(c, todo[k]).and_then(|row| {
                let mut f = file.lock().map_err(|_| CampaignError::Poisoned)?;
                f.append(&row)?;
                Ok(row)
            }) {
                Ok(row) => on_row(&row),
                Err(e) => {
                    if let Ok(mut f) = failure.lock() {
                        f.get_or_insert(e);
                    }
                }
            },
            watch,
        );
        match failure.into_inner().ok().flatten() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Run `i`: drawn, simulated in process without recording, judged (its wall time measured
/// for the row, never used).
pub fn one_run(c: &Campaign, i: u64) -> Result<Row, CampaignError> {
    let r = c.run_scenario(i)?;
    let start = Instant::now();
    let s = sim::summarize(&r.setup);
    let wall = start.elapsed().as_secs_f64();
    Ok(row_of(i, r.values, r.redraws, &s, r.setup.verdict(), wall))
}
