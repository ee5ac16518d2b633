//! `launcher campaign report DIR`: `report.md`, `report.json` and the figures of the results
//! in DIR (`campaign::CampaignReport`), the report printed.

use anyhow::{Context, Result, bail};
use std::path::Path;
use std::process::ExitCode;

pub(super) fn report(dir: &Path, campaign_path: Option<&Path>) -> Result<ExitCode> {
    let (header, rows) = campaign::results_dir::read(dir).map_err(super::usage)?;
    let campaign_file = match campaign_path {
        Some(p) => p.display().to_string(),
        None => {
            campaign::results_dir::noted_campaign(dir).unwrap_or_else(|| "CAMPAIGN.toml".into())
        }
    };
    if rows.is_empty() {
        bail!("{}: no finished runs to report", dir.display());
    }
    let r = campaign::CampaignReport::make(dir, &header, &rows, &campaign_file)?;
    let md_path = dir.join("report.md");
    std::fs::write(&md_path, &r.markdown)
        .with_context(|| format!("{}: cannot write", md_path.display()))?;
    let json_path = dir.join("report.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&r.json)?)
        .with_context(|| format!("{}: cannot write", json_path.display()))?;
    print!("{}", r.markdown);
    eprintln!(
        "launcher: report in {} and {}",
        md_path.display(),
        json_path.display()
    );
    Ok(ExitCode::SUCCESS)
}
