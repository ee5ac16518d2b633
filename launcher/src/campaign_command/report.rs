//! `launcher campaign report DIR`: from the results in DIR, `report.md` and `report.json`
//! (verdict shares with their Wilson 95 % intervals, quantiles of each error, the worst ten
//! runs with the command that reproduces each, Spearman sensitivities of the settled error and
//! of divergence to each parameter, the share diverged per bin of the strongest parameters)
//! and figures. A partial campaign is reported as such, its run count said.

use anyhow::{Context, Result, bail};
use campaign::quantile::quantile;
use campaign::spearman::spearman;
use campaign::wilson::{Z95, wilson};
use campaign::{Header, Row};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

/// Quantiles reported, as fractions.
const QUANTILES: [f64; 8] = [0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99, 1.0];
/// Bins of a parameter for the shares per bin (equal counts of runs).
const BINS: usize = 5;
/// Parameters whose bins are drawn and tabulated: the strongest this many.
const STRONGEST: usize = 3;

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

fn diverged(r: &Row) -> bool {
    r.verdict == "diverged" || r.verdict == "failed"
}

/// The results of DIR: `results.jsonl`, else its shards merged in memory, else an error.
fn load(dir: &Path) -> Result<(Header, Vec<Row>)> {
    let whole = dir.join(campaign::results_file::file_name(None));
    if whole.exists() {
        let c = campaign::results_file::read(&whole)?;
        let mut rows = c.rows;
        rows.sort_by_key(|r| r.run);
        return Ok((c.header, rows));
    }
    let shards = super::merge::shard_files(dir)?;
    if shards.is_empty() {
        bail!(runtime::usage::UsageError(format!(
            "{}: no results.jsonl and no shard files",
            dir.display()
        )));
    }
    if let Ok(merged) = campaign::results_file::merge(&shards) {
        return Ok(merged);
    }
    // Not every shard whole (a campaign under way, or a subsample run as one shard): the rows
    // there are, reported as partial.
    let mut header: Option<Header> = None;
    let mut rows = Vec::new();
    for p in &shards {
        let c = campaign::results_file::read(p)?;
        let common = Header {
            shard: None,
            ..c.header
        };
        if header.as_ref().is_some_and(|h| *h != common) {
            bail!(
                "{}: another campaign than {}",
                p.display(),
                shards[0].display()
            );
        }
        header = Some(common);
        rows.extend(c.rows);
    }
    rows.sort_by_key(|r| r.run);
    let header = header.ok_or_else(|| anyhow::anyhow!("{}: no shard files", dir.display()))?;
    Ok((header, rows))
}

pub(super) fn report(dir: &Path, campaign_path: Option<&Path>) -> Result<ExitCode> {
    let (header, rows) = load(dir)?;
    let campaign_file = match campaign_path {
        Some(p) => p.display().to_string(),
        None => std::fs::read_to_string(dir.join(super::run::CAMPAIGN_NOTE))
            .map(|s| s.trim().to_string())
            .unwrap_or_else(|_| "CAMPAIGN.toml".into()),
    };
    let n = rows.len() as u64;
    if n == 0 {
        bail!("{}: no finished runs to report", dir.display());
    }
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
    let verdicts = verdict_table(&rows, &mut md)?;
    let quantiles = quantile_table(&rows, &mut md)?;
    let mut sens_md = String::new();
    let (sens, strongest) = sensitivity_table(&rows, &header, &mut sens_md)?;
    let worst = worst_table(&rows, &header, &strongest, &campaign_file, &mut md)?;
    md += &sens_md;
    let bins = bin_table(&rows, &header, &strongest, &mut md)?;
    let figures = draw(dir, &header, &rows, &strongest, &bins)?;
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
        "bins": bins.iter().map(|(k, b)| json!({"parameter": header.columns[*k], "bins": b.bins})).collect::<Vec<_>>(),
        "figures": figures,
    });
    let md_path = dir.join("report.md");
    std::fs::write(&md_path, &md)
        .with_context(|| format!("{}: cannot write", md_path.display()))?;
    let json_path = dir.join("report.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&json)?)
        .with_context(|| format!("{}: cannot write", json_path.display()))?;
    print!("{md}");
    eprintln!(
        "launcher: report in {} and {}",
        md_path.display(),
        json_path.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn verdict_table(rows: &[Row], md: &mut String) -> Result<Value> {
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

fn quantile_table(rows: &[Row], md: &mut String) -> Result<Value> {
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

/// Diverged or failed first, then by settled ratio, largest first (not measured: worst).
fn worst_table(
    rows: &[Row],
    header: &Header,
    strongest: &[usize],
    campaign_file: &str,
    md: &mut String,
) -> Result<Value> {
    let mut order: Vec<&Row> = rows.iter().collect();
    let key = |r: &Row| (diverged(r), r.settled_ratio.unwrap_or(f64::INFINITY));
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

/// Spearman's rho of each parameter with the settled ratio and with divergence (0/1); the
/// parameters ranked by the larger magnitude. Returns the table and the strongest columns.
fn sensitivity_table(
    rows: &[Row],
    header: &Header,
    md: &mut String,
) -> Result<(Value, Vec<usize>)> {
    let settled: Vec<f64> = rows
        .iter()
        .map(|r| r.settled_ratio.unwrap_or(f64::NAN))
        .collect();
    let div: Vec<f64> = rows
        .iter()
        .map(|r| f64::from(u8::from(diverged(r))))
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

/// Bins of equal run counts of column `k`: `(low, high, share diverged, runs)`, and converged.
fn bins_of(rows: &[Row], k: usize, pick: impl Fn(&Row) -> bool) -> Vec<(f64, f64, f64, u64)> {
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

fn bin_table(
    rows: &[Row],
    header: &Header,
    strongest: &[usize],
    md: &mut String,
) -> Result<Vec<(usize, report::BinnedShare)>> {
    writeln!(
        md,
        "## Share diverged per bin of the strongest parameters\n"
    )?;
    let mut out = Vec::new();
    for &k in strongest {
        let bins = bins_of(rows, k, diverged);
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
        out.push((
            k,
            report::BinnedShare {
                label: header.columns[k].clone(),
                bins,
            },
        ));
    }
    if strongest.is_empty() {
        writeln!(
            md,
            "No parameter correlates with an outcome (all constant or too few runs).\n"
        )?;
    }
    Ok(out)
}

fn class(r: &Row) -> report::DotClass {
    match r.verdict.as_str() {
        "converged" => report::DotClass::Converged,
        "bounded" => report::DotClass::Bounded,
        _ => report::DotClass::Diverged,
    }
}

fn draw(
    dir: &Path,
    header: &Header,
    rows: &[Row],
    strongest: &[usize],
    _bins: &[(usize, report::BinnedShare)],
) -> Result<Vec<String>> {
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
