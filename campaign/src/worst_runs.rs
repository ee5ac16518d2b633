//! The worst ten runs of a campaign's report, each with the commands that make it again.

use crate::{CampaignError, Header, Row};
use serde_json::{Value, json};
use std::fmt::Write as _;

/// Diverged or failed first, then by settled ratio, largest first (not measured: worst).
pub(crate) fn worst_table(
    rows: &[Row],
    header: &Header,
    strongest: &[usize],
    campaign_file: &str,
    md: &mut String,
) -> Result<Value, CampaignError> {
    let mut order: Vec<&Row> = rows.iter().collect();
    let key = |r: &Row| (r.diverged(), r.settled_ratio.unwrap_or(f64::INFINITY));
    order.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        kb.0.cmp(&ka.0)
            .then(kb.1.total_cmp(&ka.1))
            .then(a.run.cmp(&b.run))
    });
    writeln!(
        md,
        "## The worst ten runs\n\nThe values of the strongest parameters (below) are shown; every drawn value is in report.json and in the scenario `show` writes.\n\n| run | verdict | settled ratio | strongest parameters | reproduce |\n|---|---|---|---|---|"
    )?;
    let mut out = Vec::new();
    for r in order.iter().take(10) {
        let cmd = format!(
            "launcher campaign show {campaign_file} --run {0} --out run{0}.toml && launcher sim run{0}.toml",
            r.run
        );
        let values: Vec<String> = strongest
            .iter()
            .map(|&k| format!("{} = {:.6}", header.columns[k], r.values[k]))
            .collect();
        writeln!(
            md,
            "| {} | {} | {} | {} | `{cmd}` |",
            r.run,
            r.verdict,
            r.settled_ratio.map_or("-".into(), |v| format!("{v:.4e}")),
            values.join(", ")
        )?;
        out.push(json!({"run": r.run, "verdict": r.verdict, "settled_ratio": r.settled_ratio, "values": r.values, "command": cmd}));
    }
    writeln!(md)?;
    Ok(Value::Array(out))
}
