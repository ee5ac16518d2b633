//! A campaign's report, `report.md` and `report.json`: verdict shares with their Wilson 95 %
//! intervals, quantiles of each error, the worst ten runs with the command that reproduces
//! each, Spearman sensitivities of the settled error and of divergence to each parameter, the
//! share diverged per bin of the strongest parameters, and the figures. A partial campaign is
//! reported as such, its run count said.

use crate::parameter_bins::bin_table;
use crate::report_figures::draw;
use crate::report_tables::{quantile_table, verdict_table};
use crate::sensitivity::sensitivity_table;
use crate::worst_runs::worst_table;
use crate::{CampaignError, Header, Row};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::Path;

/// The text of `report.md` and the value of `report.json`.
pub struct CampaignReport {
    pub markdown: String,
    pub json: Value,
}

impl CampaignReport {
    /// The report of `rows` (at least one), its figures drawn into `dir`; `campaign_file` is
    /// the campaign file as the commands that reproduce the worst runs name it.
    pub fn make(
        dir: &Path,
        header: &Header,
        rows: &[Row],
        campaign_file: &str,
    ) -> Result<CampaignReport, CampaignError> {
        let n = rows.len() as u64;
        let mut md = String::new();
        let partial = n < header.runs;
        writeln!(
            md,
            "# Campaign `{}`: {n} of {} runs{}\n\nSeed {}, results digest `{}` (the campaign, its scenario and robot).\n",
            header.campaign,
            header.runs,
            if partial { " (partial)" } else { "" },
            header.seed,
            header.hash
        )?;
        let verdicts = verdict_table(rows, &mut md)?;
        let quantiles = quantile_table(rows, &mut md)?;
        let mut sens_md = String::new();
        let (sens, strongest) = sensitivity_table(rows, header, &mut sens_md)?;
        let worst = worst_table(rows, header, &strongest, campaign_file, &mut md)?;
        md += &sens_md;
        let bins = bin_table(rows, header, &strongest, &mut md)?;
        let figures = draw(dir, header, rows, &strongest)?;
        writeln!(md, "## Figures\n")?;
        for f in &figures {
            writeln!(md, "![{f}]({f})")?;
        }
        let json = json!({
            "campaign": header.campaign,
            "runs_total": header.runs,
            "runs_done": n,
            "partial": partial,
            "seed": header.seed,
            "hash": header.hash,
            "verdicts": verdicts,
            "quantiles": quantiles,
            "worst": worst,
            "sensitivity": sens,
            "bins": bins.iter().map(|(k, b)| json!({"parameter": header.columns[*k], "bins": b})).collect::<Vec<_>>(),
            "figures": figures,
        });
        Ok(CampaignReport { markdown: md, json })
    }
}
