//! The results file: a header line, then one JSON row per finished run, appended and synced
//! to disk before the run counts as done, so that a campaign killed at any moment (SIGKILL, a
//! power cut) resumes where it was: every row on disk is whole, and the next start skips
//! those runs.
//!
//! Why it holds: the file is created with its header by a write to a temporary name, a sync
//! and a rename, so it never exists without a whole header; each row is one `write` of a
//! whole line to a file opened for appending, then `fdatasync`, then the run is counted. A kill
//! in the middle of a `write` can at worst leave the last line without its newline: on open,
//! a last line without a newline is cut away (that run runs again) and any other line that is
//! not a row is an error, never silently dropped. A lock (`flock`) keeps a second process off
//! the same file.

use crate::{CampaignError, Row};
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};

/// The format name in every header.
pub const FORMAT: &str = "campaign-results-1";

/// Shard `index` of `count`: the runs `i` with `i % count == index`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// `K/M`, `0 <= K < M`.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (k, m) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}`: a shard is K/M (0 <= K < M)"))?;
        let index: u64 = k
            .trim()
            .parse()
            .map_err(|_| format!("`{s}`: K is not a number"))?;
        let count: u64 = m
            .trim()
            .parse()
            .map_err(|_| format!("`{s}`: M is not a number"))?;
        if count == 0 || index >= count {
            return Err(format!("`{s}`: need 0 <= K < M"));
        }
        Ok(Shard { index, count })
    }

    pub fn contains(&self, run: u64) -> bool {
        run % self.count == self.index
    }
}

/// The name of the results file of a shard (or of the whole campaign) in its folder.
pub fn file_name(shard: Option<Shard>) -> String {
    match shard {
        None => "results.jsonl".into(),
        Some(s) => format!("results-{}-of-{}.jsonl", s.index, s.count),
    }
}

/// The first line: what made the rows.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Header {
    pub format: String,
    pub campaign: String,
    /// [`crate::Campaign::hash`].
    pub hash: String,
    pub runs: u64,
    pub seed: u64,
    pub shard: Option<Shard>,
    /// The names of each row's `values`.
    pub columns: Vec<String>,
}

impl Header {
    pub fn of(c: &crate::Campaign, shard: Option<Shard>) -> Header {
        Header {
            format: FORMAT.into(),
            campaign: c.file.name.clone(),
            hash: c.hash.clone(),
            runs: c.file.runs,
            seed: c.file.seed,
            shard,
            columns: c.columns(),
        }
    }
}

/// An open results file, appending.
pub struct ResultsFile {
    path: PathBuf,
    file: File,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> CampaignError + '_ {
    move |error| CampaignError::Io {
        path: path.to_path_buf(),
        error,
    }
}

fn results_error(path: &Path, message: impl Into<String>) -> CampaignError {
    CampaignError::Results {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// What a results file holds.
#[derive(Clone, Debug)]
pub struct Contents {
    pub header: Header,
    pub rows: Vec<Row>,
    /// Bytes of a last line cut short (a kill during its write), not a row.
    pub torn_tail: usize,
}

/// Reads a results file: the header, every row, and the length of a torn last line. A line
/// other than the last that is not a row, or a run twice, is an error.
pub fn read(path: &Path) -> Result<Contents, CampaignError> {
    let bytes = std::fs::read(path).map_err(io(path))?;
    parse(path, &bytes)
}

fn parse(path: &Path, bytes: &[u8]) -> Result<Contents, CampaignError> {
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let torn_tail = bytes.len() - whole;
    let text =
        std::str::from_utf8(&bytes[..whole]).map_err(|_| results_error(path, "not UTF-8 text"))?;
    let mut lines = text.lines();
    let header: Header = lines
        .next()
        .ok_or_else(|| results_error(path, "no header line"))
        .and_then(|l| {
            serde_json::from_str(l)
                .map_err(|e| results_error(path, format!("line 1: not a results header: {e}")))
        })?;
    if header.format != FORMAT {
        return Err(results_error(
            path,
            format!("format `{}`; this launcher reads `{FORMAT}`", header.format),
        ));
    }
    let mut rows: Vec<Row> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (n, l) in lines.enumerate() {
        let row: Row = serde_json::from_str(l)
            .map_err(|e| results_error(path, format!("line {}: not a row: {e}", n + 2)))?;
        if !seen.insert(row.run) {
            return Err(results_error(
                path,
                format!("line {}: run {} twice", n + 2, row.run),
            ));
        }
        if row.values.len() != header.columns.len() {
            return Err(results_error(
                path,
                format!(
                    "line {}: {} values for {} columns",
                    n + 2,
                    row.values.len(),
                    header.columns.len()
                ),
            ));
        }
        rows.push(row);
    }
    Ok(Contents {
        header,
        rows,
        torn_tail,
    })
}

/// Syncs a folder, so that a rename in it is on disk.
fn sync_dir(dir: &Path) -> Result<(), CampaignError> {
    File::open(dir).and_then(|d| d.sync_all()).map_err(io(dir))
}

impl ResultsFile {
    /// Opens `path` to append rows of `header`'s campaign, creating it with the header, or
    /// resuming it: its header must be `header`, a torn last line is cut away. Returns the
    /// rows already there.
    pub fn open(path: &Path, header: &Header) -> Result<(ResultsFile, Vec<Row>), CampaignError> {
        let dir = path
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !path.exists() {
            let tmp = path.with_extension("jsonl.tmp");
            let mut line =
                serde_json::to_string(header).map_err(|e| results_error(path, e.to_string()))?;
            line.push('\n');
            let mut f = File::create(&tmp).map_err(io(&tmp))?;
            f.write_all(line.as_bytes()).map_err(io(&tmp))?;
            f.sync_all().map_err(io(&tmp))?;
            std::fs::rename(&tmp, path).map_err(io(path))?;
            sync_dir(dir)?;
        }
        let file = OpenOptions::new()
            .read(true)
            .append(true)
            .open(path)
            .map_err(io(path))?;
        // SAFETY: flock on a descriptor this function owns; no memory is involved.
        if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
            return Err(results_error(path, "in use by another process (locked)"));
        }
        let contents = read(path)?;
        if contents.header != *header {
            return Err(results_error(
                path,
                format!(
                    "made by another campaign, seed, shard or version of the files (header {}); \
                     use another --out or remove it",
                    serde_json::to_string(&contents.header).unwrap_or_default()
                ),
            ));
        }
        if contents.torn_tail > 0 {
            let len = file.metadata().map_err(io(path))?.len();
            tracing::warn!(
                "{}: the last line was cut short ({} bytes, a kill during its write); removed, its run runs again",
                path.display(),
                contents.torn_tail
            );
            file.set_len(len - contents.torn_tail as u64)
                .map_err(io(path))?;
            file.sync_all().map_err(io(path))?;
        }
        Ok((
            ResultsFile {
                path: path.to_path_buf(),
                file,
            },
            contents.rows,
        ))
    }

    /// Appends `row` as one line and syncs it to disk; the run is done when this returns.
    pub fn append(&mut self, row: &Row) -> Result<(), CampaignError> {
        let mut line =
            serde_json::to_string(row).map_err(|e| results_error(&self.path, e.to_string()))?;
        line.push('\n');
        // One write of the whole line (a file opened for appending writes it at the end).
        let n = self.file.write(line.as_bytes()).map_err(io(&self.path))?;
        if n != line.len() {
            return Err(results_error(
                &self.path,
                format!(
                    "wrote {n} of {} bytes of run {}'s row (disk full?)",
                    line.len(),
                    row.run
                ),
            ));
        }
        self.file.sync_data().map_err(io(&self.path))
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Writes `rows` (sorted by run) under `header` to `path` at once (temporary file, sync,
/// rename): the merged file.
pub fn write_all(path: &Path, header: &Header, rows: &[Row]) -> Result<(), CampaignError> {
    let mut text = serde_json::to_string(header).map_err(|e| results_error(path, e.to_string()))?;
    text.push('\n');
    for r in rows {
        text.push_str(&serde_json::to_string(r).map_err(|e| results_error(path, e.to_string()))?);
        text.push('\n');
    }
    let tmp = path.with_extension("jsonl.tmp");
    let mut f = File::create(&tmp).map_err(io(&tmp))?;
    f.write_all(text.as_bytes()).map_err(io(&tmp))?;
    f.sync_all().map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))?;
    sync_dir(
        path.parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new(".")),
    )
}

/// The shards' files joined: every shard `0..M` of one campaign present and complete, each run
/// once; rows sorted by run, under the campaign's header without a shard.
pub fn merge(paths: &[PathBuf]) -> Result<(Header, Vec<Row>), CampaignError> {
    let first = paths
        .first()
        .ok_or_else(|| results_error(Path::new("."), "no shard files to merge"))?;
    let mut header: Option<Header> = None;
    let mut shards = std::collections::BTreeSet::new();
    let mut rows: Vec<Row> = Vec::new();
    for p in paths {
        let c = read(p)?;
        if c.torn_tail > 0 {
            return Err(results_error(
                p,
                "its last line is cut short: resume that shard first",
            ));
        }
        let shard = c
            .header
            .shard
            .ok_or_else(|| results_error(p, "not a shard's file (no `shard` in its header)"))?;
        let common = Header {
            shard: None,
            ..c.header.clone()
        };
        match &header {
            None => header = Some(common),
            Some(h) if *h != common => {
                return Err(results_error(
                    p,
                    format!("another campaign than {}", first.display()),
                ));
            }
            Some(_) => {}
        }
        if !shards.insert(shard.index) {
            return Err(results_error(
                p,
                format!("shard {} given twice", shard.index),
            ));
        }
        let expected = (0..c.header.runs).filter(|&i| shard.contains(i)).count();
        if c.rows.len() != expected {
            return Err(results_error(
                p,
                format!(
                    "shard {}/{}: {} of its {expected} runs done",
                    shard.index,
                    shard.count,
                    c.rows.len()
                ),
            ));
        }
        if let Some(r) = c.rows.iter().find(|r| !shard.contains(r.run)) {
            return Err(results_error(
                p,
                format!(
                    "run {} is not of shard {}/{}",
                    r.run, shard.index, shard.count
                ),
            ));
        }
        let count = shard.count;
        if shards.len() as u64 > count || shards.iter().any(|&k| k >= count) {
            return Err(results_error(p, "shards of different counts"));
        }
        rows.extend(c.rows);
    }
    let header = header.ok_or_else(|| results_error(first, "no header"))?;
    let count = read(first)?.header.shard.map_or(1, |s| s.count);
    if shards.len() as u64 != count {
        let missing: Vec<String> = (0..count)
            .filter(|k| !shards.contains(k))
            .map(|k| k.to_string())
            .collect();
        return Err(results_error(
            first,
            format!("shards missing: {} of {count}", missing.join(", ")),
        ));
    }
    rows.sort_by_key(|r| r.run);
    Ok((header, rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(shard: Option<Shard>) -> Header {
        Header {
            format: FORMAT.into(),
            campaign: "t".into(),
            hash: "h".into(),
            runs: 4,
            seed: 1,
            shard,
            columns: vec!["a".into()],
        }
    }

    fn row(run: u64) -> Row {
        Row {
            run,
            values: vec![run as f64],
            redraws: 0,
            verdict: "converged".into(),
            base_settled_pos_m: Some(1e-3),
            base_settled_rot_rad: None,
            ee_settled_pos_m: Some(2e-3),
            ee_settled_rot_rad: Some(3e-3),
            base_peak_pos_m: Some(0.1),
            base_peak_rot_rad: Some(0.1),
            ee_peak_pos_m: Some(0.1),
            ee_peak_rot_rad: Some(0.1),
            settled_ratio: Some(0.004),
            pc_peak_force_n: Some(1.0),
            pc_peak_torque_nm: Some(0.5),
            pc_periods_active: 3,
            energy_min_j: Some(-0.1),
            simulated_s: 6.0,
            wall_s: 0.1,
        }
    }

    fn dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("campaign-results-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_torn_last_line_is_cut_and_its_run_not_counted() {
        let d = dir("torn");
        let p = d.join("results.jsonl");
        {
            let (mut f, rows) = ResultsFile::open(&p, &header(None)).unwrap();
            assert!(rows.is_empty());
            f.append(&row(0)).unwrap();
            f.append(&row(2)).unwrap();
        }
        let mut bytes = std::fs::read(&p).unwrap();
        let whole = bytes.len();
        let line = serde_json::to_string(&row(1)).unwrap();
        bytes.extend_from_slice(&line.as_bytes()[..line.len() / 2]);
        std::fs::write(&p, &bytes).unwrap();
        let (mut f, rows) = ResultsFile::open(&p, &header(None)).unwrap();
        assert_eq!(rows.iter().map(|r| r.run).collect::<Vec<_>>(), [0, 2]);
        assert_eq!(std::fs::metadata(&p).unwrap().len() as usize, whole);
        f.append(&row(1)).unwrap();
        drop(f);
        let c = read(&p).unwrap();
        assert_eq!(c.rows.iter().map(|r| r.run).collect::<Vec<_>>(), [0, 2, 1]);
        assert_eq!(c.rows[2], row(1));
        // Another campaign's header is refused; so is a second opener.
        let mut other = header(None);
        other.seed = 2;
        assert!(ResultsFile::open(&p, &other).is_err());
        let (_held, _) = ResultsFile::open(&p, &header(None)).unwrap();
        let e = ResultsFile::open(&p, &header(None))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("locked"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_bad_line_inside_is_an_error_not_dropped() {
        let d = dir("bad");
        let p = d.join("results.jsonl");
        let mut text = serde_json::to_string(&header(None)).unwrap() + "\n";
        text += "{\"run\": 0}\n";
        text += &(serde_json::to_string(&row(1)).unwrap() + "\n");
        std::fs::write(&p, text).unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains("line 2: not a row"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn merge_wants_every_shard_whole() {
        let d = dir("merge");
        let mut paths = Vec::new();
        for k in 0..2 {
            let s = Shard { index: k, count: 2 };
            let p = d.join(file_name(Some(s)));
            let (mut f, _) = ResultsFile::open(&p, &header(Some(s))).unwrap();
            for run in (0..4).filter(|r| s.contains(*r)).rev() {
                f.append(&row(run)).unwrap();
            }
            paths.push(p);
        }
        let (h, rows) = merge(&paths).unwrap();
        assert_eq!(h, header(None));
        assert_eq!(rows, (0..4).map(row).collect::<Vec<_>>());
        let e = merge(&paths[..1]).unwrap_err().to_string();
        assert!(e.contains("shards missing: 1 of 2"), "{e}");
        assert!(Shard::parse("2/2").is_err() && Shard::parse("1/2").is_ok());
        let _ = std::fs::remove_dir_all(&d);
    }
}
