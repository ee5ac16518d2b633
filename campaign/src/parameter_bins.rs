//! A parameter's runs in bins of equal counts, and the share of the runs of each bin that
//! diverged (or converged): the report's table for the strongest parameters, and its figure.

use crate::{CampaignError, Header, Row};
use std::fmt::Write as _;

/// Bins of a parameter for the shares per bin (equal counts of runs).
const BINS: usize = 5;

/// One bin: `(low, high, share, runs)`.
pub type Bin = (f64, f64, f64, u64);

/// Bins of equal run counts of column `k`: `(low, high, share diverged, runs)`, and converged.
pub(crate) fn bins_of(rows: &[Row], k: usize, pick: impl Fn(&Row) -> bool) -> Vec<Bin> {
    let mut v: Vec<(f64, bool)> = rows.iter().map(|r| (r.values[k], pick(r))).collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = v.len();
    let bins = BINS.min(n.max(1));
    (0..bins)
        .filter_map(|b| {
            let (i0, i1) = (b * n / bins, (b + 1) * n / bins);
            let part = v.get(i0..i1).filter(|p| !p.is_empty())?;
            let hits = part.iter().filter(|x| x.1).count();
            Some((
                part[0].0,
                part[part.len() - 1].0,
                hits as f64 / part.len() as f64,
                part.len() as u64,
            ))
        })
        .collect()
}

/// The bins of each of the `strongest` columns: their table in `md`, and `(column, bins)`.
pub(crate) fn bin_table(
    rows: &[Row],
    header: &Header,
    strongest: &[usize],
    md: &mut String,
) -> Result<Vec<(usize, Vec<Bin>)>, CampaignError> {
    writeln!(
        md,
        "## Share diverged per bin of the strongest parameters\n"
    )?;
    let mut out = Vec::new();
    for &k in strongest {
        let bins = bins_of(rows, k, Row::diverged);
        writeln!(
            md,
            "`{}`:\n\n| from | to | runs | diverged or failed |\n|---|---|---|---|",
            header.columns[k]
        )?;
        for b in &bins {
            writeln!(
                md,
                "| {:.6} | {:.6} | {} | {:.1} % |",
                b.0,
                b.1,
                b.3,
                100.0 * b.2
            )?;
        }
        writeln!(md)?;
        out.push((k, bins));
    }
    if strongest.is_empty() {
        writeln!(
            md,
            "No parameter correlates with an outcome (all constant or too few runs).\n"
        )?;
    }
    Ok(out)
}
