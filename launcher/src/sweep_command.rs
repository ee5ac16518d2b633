//! `launcher sweep`: a stability map. A grid of simulations over the base period `T_b` and a
//! second parameter, with the passivity controller off and on, on all cores.

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use launcher::signals;
use launcher::usage::UsageError;
use report::{SweepCell, SweepGrid, Verdict};
use scenario::{Overrides, ScenarioFile, Setup};
use serde::Serialize;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The most cells a map may have (each is one simulation, twice: PC off and on).
pub const MAX_CELLS: usize = 4096;

/// Progress lines this often when stderr is not a terminal.
const PROGRESS_LINE_EVERY: Duration = Duration::from_secs(5);

/// The second axis of the map.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum YAxis {
    /// Scale factor on the base damping gains `base.kd`.
    KdScale,
    /// Delay of the base command on its way to the plant (ms), `channels.base_to_plant.delay_s`.
    BaseDelay,
}

#[derive(Clone, Debug, clap::Args)]
pub struct SweepArgs {
    pub scenario: PathBuf,
    /// Output folder; a folder that holds an earlier sweep is refused unless --force.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Remove the files of an earlier sweep in --out first (only the files this tool writes).
    #[arg(long)]
    pub force: bool,
    #[arg(long, value_enum, default_value = "kd-scale")]
    pub y: YAxis,
    /// Smallest and largest T_b (s); log-spaced, rounded to multiples of t_m_s.
    #[arg(long, default_value_t = 0.001)]
    pub tb_min: f64,
    #[arg(long, default_value_t = 1.0)]
    pub tb_max: f64,
    /// Number of T_b values (x-steps times y-steps at most 4096).
    #[arg(long, default_value_t = 8)]
    pub x_steps: usize,
    /// Range of the y parameter (kd scale, or delay in ms); linear.
    #[arg(long, default_value_t = 0.25)]
    pub y_min: f64,
    #[arg(long, default_value_t = 2.0)]
    pub y_max: f64,
    /// Number of y values.
    #[arg(long, default_value_t = 8)]
    pub y_steps: usize,
    /// Simulated time per run (s); default: the scenario's.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Worker threads; default: all cores.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Also run every cell with the PC on the spring energy budget (`budget = "spring"`,
    /// `sampling = "exact"`, `deficit = "threshold"`, `e0 = 0`) and draw `sweep_pc_budget.png`.
    #[arg(long)]
    pub budget: bool,
}

/// How a cell runs the passivity controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PcVariant {
    Off,
    /// As the scenario configures it.
    On,
    /// The spring energy budget with the exact observer.
    Budget,
}

fn grid_x(a: &SweepArgs, t_m: f64) -> Result<Vec<f64>> {
    if !(a.tb_min > 0.0 && a.tb_max >= a.tb_min && a.tb_max.is_finite()) || a.x_steps == 0 {
        bail!(UsageError(
            "--tb-min/--tb-max/--x-steps: need 0 < tb-min <= tb-max and at least one step".into()
        ));
    }
    let mut xs: Vec<f64> = (0..a.x_steps)
        .map(|i| {
            let f = if a.x_steps == 1 {
                0.0
            } else {
                i as f64 / (a.x_steps - 1) as f64
            };
            let t = a.tb_min * (a.tb_max / a.tb_min).powf(f);
            (t / t_m).round().max(1.0) * t_m
        })
        .collect();
    xs.dedup_by(|a, b| (*a - *b).abs() < 0.5 * t_m);
    Ok(xs)
}

fn grid_y(a: &SweepArgs) -> Result<Vec<f64>> {
    if !(a.y_min.is_finite() && a.y_max >= a.y_min && a.y_max.is_finite()) || a.y_steps == 0 {
        bail!(UsageError(
            "--y-min/--y-max/--y-steps: need y-min <= y-max and at least one step".into()
        ));
    }
    if matches!(a.y, YAxis::KdScale) && a.y_min < 0.0 {
        bail!(UsageError(format!(
            "--y-min {}: a damping scale must be >= 0",
            a.y_min
        )));
    }
    if matches!(a.y, YAxis::BaseDelay) && a.y_min < 0.0 {
        bail!(UsageError(format!(
            "--y-min {}: a delay must be >= 0 ms",
            a.y_min
        )));
    }
    let n = a.y_steps;
    let mut ys: Vec<f64> = (0..n)
        .map(|i| {
            a.y_min
                + (a.y_max - a.y_min)
                    * if n == 1 {
                        0.0
                    } else {
                        i as f64 / (n - 1) as f64
                    }
        })
        .collect();
    ys.dedup();
    Ok(ys)
}

/// The scenario of one cell: `T_b = x`, the y parameter, the PC on or off.
fn cell_file(base: &ScenarioFile, axis: YAxis, x: f64, y: f64, pc: PcVariant) -> ScenarioFile {
    let mut f = base.clone();
    f.t_b_s = x;
    f.passivity.enabled = pc != PcVariant::Off;
    if pc == PcVariant::Budget {
        f.passivity.budget = passivity::Budget::Spring;
        f.passivity.sampling = passivity::EnergySampling::Exact;
        f.passivity.deficit = passivity::Deficit::Threshold;
        f.passivity.e0 = [0.0; 6];
    }
    match axis {
        YAxis::KdScale => f.base.kd.iter_mut().for_each(|k| *k *= y),
        YAxis::BaseDelay => f.channels.base_to_plant.delay_s = y * 1e-3,
    }
    f
}

/// The worst of the four errors (base and end effector, position and rotation), each over its
/// floored initial value; `None` if any is not measured.
fn worst_ratio(
    s: &sim::Summary,
    rule: &scenario::VerdictRule,
    pick: impl Fn(&sim::ErrorSummary) -> [Option<f64>; 2],
) -> Option<f64> {
    let mut w: Option<f64> = None;
    for e in [&s.base_error, &s.ee_error] {
        let floors = [
            e.initial_pos.max(rule.floor_pos_m),
            e.initial_rot.max(rule.floor_rot_rad),
        ];
        for (v, i) in pick(e).into_iter().zip(floors) {
            let v = v? / i;
            w = Some(w.map_or(v, |w| if v.is_nan() || v > w { v } else { w }));
        }
    }
    w
}

/// One cell: run the scenario with `T_b = x` and the y parameter, judge it.
fn cell(
    base: &ScenarioFile,
    path: &Path,
    axis: YAxis,
    x: f64,
    y: f64,
    pc: PcVariant,
) -> Result<SweepCell> {
    let setup = Setup::new(cell_file(base, axis, x, y, pc), path)?;
    let s = sim::summarize(&setup);
    let rule = setup.verdict();
    Ok(SweepCell {
        x,
        y,
        verdict: Some(match s.verdict {
            sim::Verdict::Converged => Verdict::Converged,
            sim::Verdict::Bounded => Verdict::Bounded,
            sim::Verdict::Diverged => Verdict::Diverged,
            // A cell runs to its end on virtual time in this process (an interrupted sweep
            // lets the cells in flight finish); a latched input would be a failed cell, which
            // the map has no colour for: said, not drawn as something else.
            other => bail!("sweep cell T_b = {x} s, y = {y}: verdict {other:?}"),
        }),
        settled_error_ratio: worst_ratio(&s, rule, |e| [e.settled_pos, e.settled_rot]),
        max_error_ratio: worst_ratio(&s, rule, |e| [Some(e.max_pos), Some(e.max_rot)]),
    })
}

/// `sweep.json`.
#[derive(Serialize)]
struct SweepOutput {
    scenario: String,
    /// `true` when a signal stopped the sweep: cells not run have `verdict: null`.
    partial: bool,
    /// Runs done, of all runs of both maps.
    runs_done: usize,
    runs_total: usize,
    x_label: String,
    y_label: String,
    x: Vec<f64>,
    y: Vec<f64>,
    /// The order of the cell lists (each cell also carries its own `x` and `y`).
    order: &'static str,
    pc_off: Vec<SweepCell>,
    pc_on: Vec<SweepCell>,
    /// With `--budget`: the PC on the spring budget; `null` when not run.
    pc_budget: Option<Vec<SweepCell>>,
}

pub fn sweep(a: &SweepArgs) -> Result<ExitCode> {
    let overrides = Overrides {
        impair: Vec::new(),
        duration_s: a.duration,
    };
    let setup = Setup::load_with_overrides(&a.scenario, &overrides)?;
    let file = setup.file().clone();
    if a.x_steps.saturating_mul(a.y_steps) > MAX_CELLS {
        bail!(UsageError(format!(
            "--x-steps {} x --y-steps {}: {} cells per map; at most {MAX_CELLS}",
            a.x_steps,
            a.y_steps,
            a.x_steps as u128 * a.y_steps as u128
        )));
    }
    let xs = grid_x(a, file.t_m_s)?;
    let ys = grid_y(a)?;
    let n = xs.len() * ys.len();
    let y_label = match a.y {
        YAxis::KdScale => "base kd scale [-]".to_string(),
        YAxis::BaseDelay => "base command delay [ms]".to_string(),
    };
    // Every x and every y of the grid makes a valid scenario (the error names the flag).
    for &x in &xs {
        Setup::new(cell_file(&file, a.y, x, ys[0], PcVariant::On), setup.path())
            .map_err(|e| e.blame_flag(format!("--tb-min/--tb-max: T_b = {x} s")))?;
    }
    for &y in &ys {
        Setup::new(cell_file(&file, a.y, xs[0], y, PcVariant::On), setup.path())
            .map_err(|e| e.blame_flag(format!("--y-min/--y-max: {y_label} = {y}")))?;
    }
    launcher::out_dir::prepare(
        Some(&a.out),
        &file.name,
        a.force,
        &launcher::out_dir::SWEEP_FILES,
    )?;
    signals::install().context("installing the SIGINT/SIGTERM handler")?;
    let jobs = a
        .jobs
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .max(1);
    let mut variants = vec![PcVariant::Off, PcVariant::On];
    if a.budget {
        variants.push(PcVariant::Budget);
    }
    let tasks: Vec<(usize, PcVariant)> = variants
        .into_iter()
        .flat_map(|pc| (0..n).map(move |i| (i, pc)))
        .collect();
    let terminal = std::io::stderr().is_terminal();
    let bar = if terminal {
        let bar = ProgressBar::new(tasks.len() as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs, {elapsed} elapsed, about {eta} left",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        launcher::progress::show(&bar);
        bar
    } else {
        ProgressBar::hidden()
    };
    tracing::info!(
        "sweep of {}: {n} cells, {} runs on {jobs} threads, into {}",
        file.name,
        tasks.len(),
        a.out.display()
    );
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let busy = AtomicUsize::new(jobs);
    let results: Mutex<Vec<Option<Result<SweepCell>>>> =
        Mutex::new((0..tasks.len()).map(|_| None).collect());
    let start = Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                // After a signal the cells in flight finish and no new one starts.
                while !signals::stopped() {
                    let t = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&(i, pc)) = tasks.get(t) else { break };
                    let (x, y) = (xs[i % xs.len()], ys[i / xs.len()]);
                    let r = cell(&file, setup.path(), a.y, x, y, pc);
                    if let Ok(mut v) = results.lock() {
                        v[t] = Some(r);
                    }
                    done.fetch_add(1, Ordering::Relaxed);
                    bar.inc(1);
                }
                busy.fetch_sub(1, Ordering::Relaxed);
            });
        }
        // Without a terminal: a progress line every few seconds.
        if !terminal {
            let mut last = Instant::now();
            while busy.load(Ordering::Relaxed) > 0 {
                std::thread::sleep(Duration::from_millis(50));
                if last.elapsed() >= PROGRESS_LINE_EVERY {
                    last = Instant::now();
                    tracing::info!(
                        "sweep: {}/{} runs, {:.0} s elapsed",
                        done.load(Ordering::Relaxed),
                        tasks.len(),
                        start.elapsed().as_secs_f64()
                    );
                }
            }
        }
    });
    launcher::progress::clear(&bar);
    let results = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a sweep worker panicked"))?;
    let mut cells = Vec::with_capacity(results.len());
    for (t, r) in results.into_iter().enumerate() {
        let i = tasks[t].0;
        cells.push(match r {
            Some(r) => r?,
            None => SweepCell::not_run(xs[i % xs.len()], ys[i / xs.len()]),
        });
    }
    let runs_done = cells.iter().filter(|c| c.verdict.is_some()).count();
    let partial = runs_done < tasks.len();
    if partial {
        tracing::warn!(
            "interrupted: {runs_done} of {} runs done; writing what is done, marked partial",
            tasks.len()
        );
    }
    let x_label = "T_b [s]".to_string();
    let out = SweepOutput {
        scenario: file.name.clone(),
        partial,
        runs_done,
        runs_total: tasks.len(),
        x_label: x_label.clone(),
        y_label: y_label.clone(),
        x: xs.clone(),
        y: ys.clone(),
        order: "row-major: y outer, x inner (cells[j * x.len() + i] is at x[i], y[j])",
        pc_off: cells[..n].to_vec(),
        pc_on: cells[n..2 * n].to_vec(),
        pc_budget: a.budget.then(|| cells[2 * n..].to_vec()),
    };
    let note = if partial {
        format!(" (partial: {runs_done} of {} runs)", tasks.len())
    } else {
        String::new()
    };
    let mut maps = vec![
        ("sweep_pc_off.png", &out.pc_off, "passivity controller off"),
        ("sweep_pc_on.png", &out.pc_on, "passivity controller on"),
    ];
    if let Some(cells) = &out.pc_budget {
        maps.push((
            "sweep_pc_budget.png",
            cells,
            "passivity controller on, spring budget",
        ));
    }
    for (name, cells, title) in maps {
        let grid = SweepGrid {
            x_label: x_label.clone(),
            y_label: y_label.clone(),
            x: xs.clone(),
            y: ys.clone(),
            cells: cells.clone(),
        };
        let path = a.out.join(name);
        report::render_sweep(&grid, &format!("{}: {title}{note}", file.name), &path)
            .with_context(|| format!("{}: drawing", path.display()))?;
        println!("{}", path.display());
    }
    let json_path = a.out.join("sweep.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&out)?)
        .with_context(|| format!("{}: cannot write", json_path.display()))?;
    println!("{}", json_path.display());
    Ok(match signals::received() {
        Some(sig) if partial => ExitCode::from((128 + sig.clamp(1, 127)) as u8),
        _ => ExitCode::SUCCESS,
    })
}
