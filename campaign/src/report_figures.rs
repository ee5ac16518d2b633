//! The figures of a campaign's report (drawn by the `report` crate): the histogram of the
//! settled ratio, the ratio against the two strongest parameters, the share converged per bin
//! of each parameter.

use crate::parameter_bins::bins_of;
use crate::{CampaignError, Header, Row};
use std::path::Path;

fn class(r: &Row) -> report::DotClass {
    match r.verdict.as_str() {
        "converged" => report::DotClass::Converged,
        "bounded" => report::DotClass::Bounded,
        _ => report::DotClass::Diverged,
    }
}

/// The figures drawn into `dir`; their file names.
pub(crate) fn draw(
    dir: &Path,
    header: &Header,
    rows: &[Row],
    strongest: &[usize],
) -> Result<Vec<String>, CampaignError> {
    let title = format!("{}: {} runs", header.campaign, rows.len());
    let mut files = Vec::new();
    let log_ratio: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.settled_ratio)
        .map(f64::log10)
        .collect();
    let name = "campaign_settled_hist.png";
    report::render_histogram(
        &dir.join(name),
        &title,
        "log10(worst settled error / initial)",
        &log_ratio,
        30,
    )?;
    files.push(name.to_string());
    for (j, &k) in strongest.iter().take(2).enumerate() {
        let dots: Vec<report::RunDot> = rows
            .iter()
            .map(|r| report::RunDot {
                x: r.values[k],
                y: r.settled_ratio.map_or(f64::NAN, f64::log10),
                class: class(r),
            })
            .collect();
        let name = format!("campaign_scatter_{j}.png");
        let unmeasured = rows.iter().filter(|r| r.settled_ratio.is_none()).count();
        report::render_scatter(
            &dir.join(&name),
            &format!("{title} ({unmeasured} without a settled error, not drawn)"),
            &header.columns[k],
            "log10(worst settled error / initial)",
            &dots,
        )?;
        files.push(name);
    }
    // The strongest parameters first, then the others in column order.
    let mut order: Vec<usize> = strongest.to_vec();
    // A column drawn constant (a zero product of inertia scaled) has no bins to show.
    let varies = |k: usize| rows.iter().any(|r| r.values[k] != rows[0].values[k]);
    order.extend((0..header.columns.len()).filter(|&k| !strongest.contains(&k) && varies(k)));
    let panels: Vec<report::BinnedShare> = order
        .into_iter()
        .map(|k| report::BinnedShare {
            label: header.columns[k].clone(),
            bins: bins_of(rows, k, |r| r.verdict == "converged"),
        })
        .collect();
    if !panels.is_empty() {
        let name = "campaign_success_per_bin.png";
        report::render_binned_shares(
            &dir.join(name),
            &format!("{title}: share converged per bin of each parameter"),
            "converged",
            &panels[..panels.len().min(9)],
        )?;
        files.push(name.to_string());
    }
    Ok(files)
}
