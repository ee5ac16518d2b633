//! How strongly each drawn parameter goes with the outcome: Spearman's rank correlation with
//! the settled ratio and with divergence, the strongest parameters first.

use crate::spearman::spearman;
use crate::{CampaignError, Header, Row};
use serde_json::{Value, json};
use std::fmt::Write as _;

/// Parameters whose bins are drawn and tabulated: the strongest this many.
const STRONGEST: usize = 3;

/// Spearman's rho of each parameter with the settled ratio and with divergence (0/1); the
/// parameters ranked by the larger magnitude. Returns the table and the strongest columns.
pub(crate) fn sensitivity_table(
    rows: &[Row],
    header: &Header,
    md: &mut String,
) -> Result<(Value, Vec<usize>), CampaignError> {
    let settled: Vec<f64> = rows
        .iter()
        .map(|r| r.settled_ratio.unwrap_or(f64::NAN))
        .collect();
    let div: Vec<f64> = rows
        .iter()
        .map(|r| f64::from(u8::from(r.diverged())))
        .collect();
    let mut s: Vec<(usize, Option<f64>, Option<f64>)> = (0..header.columns.len())
        .map(|k| {
            let x: Vec<f64> = rows.iter().map(|r| r.values[k]).collect();
            (k, spearman(&x, &settled), spearman(&x, &div))
        })
        .collect();
    let strength = |e: &(usize, Option<f64>, Option<f64>)| {
        e.1.map_or(0.0, f64::abs).max(e.2.map_or(0.0, f64::abs))
    };
    s.sort_by(|a, b| strength(b).total_cmp(&strength(a)));
    writeln!(
        md,
        "## Sensitivity (Spearman rank correlation)\n\n| parameter | with settled ratio | with divergence |\n|---|---|---|"
    )?;
    let fmt = |v: Option<f64>| v.map_or("- (constant or too few)".into(), |v| format!("{v:+.3}"));
    let mut out = Vec::new();
    for (k, a, b) in &s {
        writeln!(md, "| {} | {} | {} |", header.columns[*k], fmt(*a), fmt(*b))?;
        out.push(json!({"parameter": header.columns[*k], "settled_ratio": a, "diverged": b}));
    }
    writeln!(
        md,
        "\n(|rho| of 2/sqrt(n) = {:.3} is about the 95 % noise level of a rank correlation of independent values.)\n",
        2.0 / (rows.len() as f64).sqrt()
    )?;
    let strongest = s
        .iter()
        .filter(|e| strength(e) > 0.0)
        .take(STRONGEST)
        .map(|e| e.0)
        .collect();
    Ok((Value::Array(out), strongest))
}
