//! The tables of a campaign's report that describe its outcomes: the share of each verdict with
//! its Wilson 95 % interval, and the quantiles of each error (the runs that measured it).

use crate::quantile::quantile;
use crate::wilson::{Z95, wilson};
use crate::{CampaignError, Row};
use serde_json::{Value, json};
use std::fmt::Write as _;

/// Quantiles reported, as fractions.
const QUANTILES: [f64; 8] = [0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99, 1.0];

/// The outcomes whose quantiles are given: name, unit, value of a row.
type Outcome = (&'static str, &'static str, fn(&Row) -> Option<f64>);

const OUTCOMES: [Outcome; 12] = [
    ("settled_ratio", "-", |r| r.settled_ratio),
    ("base_settled_pos_m", "m", |r| r.base_settled_pos_m),
    ("base_settled_rot_rad", "rad", |r| r.base_settled_rot_rad),
    ("ee_settled_pos_m", "m", |r| r.ee_settled_pos_m),
    ("ee_settled_rot_rad", "rad", |r| r.ee_settled_rot_rad),
    ("base_peak_pos_m", "m", |r| r.base_peak_pos_m),
    ("ee_peak_pos_m", "m", |r| r.ee_peak_pos_m),
    ("pc_peak_force_n", "N", |r| r.pc_peak_force_n),
    ("pc_peak_torque_nm", "N m", |r| r.pc_peak_torque_nm),
    ("pc_periods_active", "periods", |r| {
        Some(r.pc_periods_active as f64)
    }),
    ("energy_min_j", "J", |r| r.energy_min_j),
    ("wall_s", "s", |r| Some(r.wall_s)),
];

pub(crate) fn verdict_table(rows: &[Row], md: &mut String) -> Result<Value, CampaignError> {
    let n = rows.len() as u64;
    writeln!(
        md,
        "## Verdicts\n\n| verdict | runs | share | Wilson 95 % |\n|---|---|---|---|"
    )?;
    let mut out = serde_json::Map::new();
    for v in ["converged", "bounded", "diverged", "failed"] {
        let k = rows.iter().filter(|r| r.verdict == v).count() as u64;
        let (lo, hi) = wilson(k, n, Z95).unwrap_or((f64::NAN, f64::NAN));
        writeln!(
            md,
            "| {v} | {k} | {:.1} % | {:.1} to {:.1} % |",
            100.0 * k as f64 / n as f64,
            100.0 * lo,
            100.0 * hi
        )?;
        out.insert(
            v.into(),
            json!({"runs": k, "share": k as f64 / n as f64, "wilson95": [lo, hi]}),
        );
    }
    writeln!(md)?;
    Ok(Value::Object(out))
}

pub(crate) fn quantile_table(rows: &[Row], md: &mut String) -> Result<Value, CampaignError> {
    write!(md, "## Quantiles\n\n| outcome | unit | measured |")?;
    for q in QUANTILES {
        write!(md, " {} % |", q * 100.0)?;
    }
    writeln!(md, "\n|---|---|---|{}", "---|".repeat(QUANTILES.len()))?;
    let mut out = serde_json::Map::new();
    for (name, unit, f) in OUTCOMES {
        let xs: Vec<f64> = rows.iter().filter_map(f).collect();
        let qs: Vec<Option<f64>> = QUANTILES.iter().map(|&q| quantile(&xs, q)).collect();
        write!(md, "| {name} | {unit} | {} |", xs.len())?;
        for q in &qs {
            match q {
                Some(v) => write!(md, " {v:.4e} |")?,
                None => write!(md, " - |")?,
            }
        }
        writeln!(md)?;
        out.insert(
            name.into(),
            json!({"unit": unit, "measured": xs.len(), "q": QUANTILES, "values": qs}),
        );
    }
    writeln!(
        md,
        "\n(`measured`: runs that measured it; a run stopped before its settle window has no settled error.)\n"
    )?;
    Ok(Value::Object(out))
}
