//! A campaign's output folder: its results (`results.jsonl`, or the shards'
//! `results-K-of-M.jsonl`) and the note of the campaign file that made them (`campaign.txt`,
//! for the commands a report gives).

use crate::results_file::{self, file_name, merge};
use crate::{CampaignError, Header, Row};
use std::path::{Path, PathBuf};

/// The campaign file's path noted in the output folder, for `campaign report`'s commands.
pub const CAMPAIGN_NOTE: &str = "campaign.txt";

/// The shard files in `dir` (`results-K-of-M.jsonl`), by name.
pub fn shard_files(dir: &Path) -> Result<Vec<PathBuf>, CampaignError> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|error| CampaignError::ReadDir {
            path: dir.to_path_buf(),
            error,
        })?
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

/// The results of `dir`, sorted by run: `results.jsonl`, else its shards merged in memory (the
/// rows there are when not every shard is whole), else [`CampaignError::NoResults`].
pub fn read(dir: &Path) -> Result<(Header, Vec<Row>), CampaignError> {
    let whole = dir.join(file_name(None));
    if whole.exists() {
        let c = results_file::read(&whole)?;
        let mut rows = c.rows;
        rows.sort_by_key(|r| r.run);
        return Ok((c.header, rows));
    }
    let shards = shard_files(dir)?;
    if shards.is_empty() {
        return Err(CampaignError::NoResults {
            dir: dir.to_path_buf(),
        });
    }
    if let Ok(merged) = merge(&shards) {
        return Ok(merged);
    }
    // Not every shard whole (a campaign under way, or a subsample run as one shard): the rows
    // there are, reported as partial.
    let mut header: Option<Header> = None;
    let mut rows = Vec::new();
    for p in &shards {
        let c = results_file::read(p)?;
        let common = Header {
            shard: None,
            ..c.header
        };
        if header.as_ref().is_some_and(|h| *h != common) {
            return Err(CampaignError::Results {
                path: p.clone(),
                message: format!("another campaign than {}", shards[0].display()),
            });
        }
        header = Some(common);
        rows.extend(c.rows);
    }
    rows.sort_by_key(|r| r.run);
    let header = header.ok_or_else(|| CampaignError::Results {
        path: dir.to_path_buf(),
        message: "no shard files".into(),
    })?;
    Ok((header, rows))
}

/// `out/campaign.txt`: the campaign file as given (written once, atomically).
pub fn note_campaign(out: &Path, file: &Path) -> Result<(), CampaignError> {
    let note = out.join(CAMPAIGN_NOTE);
    if note.exists() {
        return Ok(());
    }
    let tmp = out.join(format!("{CAMPAIGN_NOTE}.{}", std::process::id()));
    std::fs::write(&tmp, format!("{}\n", file.display()))
        .and_then(|()| std::fs::rename(&tmp, &note))
        .map_err(|error| CampaignError::Write { path: note, error })
}

/// The campaign file noted in `dir`, if any.
pub fn noted_campaign(dir: &Path) -> Option<String> {
    std::fs::read_to_string(dir.join(CAMPAIGN_NOTE))
        .map(|s| s.trim().to_string())
        .ok()
}
