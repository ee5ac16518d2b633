//! `launcher sweep`: a stability map. A grid of simulations over the base period `T_b` and a
//! second parameter, with the passivity controller off and on, on all cores.

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use report::{SweepCell, SweepGrid, Verdict};
use scenario::{ScenarioFile, Setup};
use serde::Serialize;
use sim::SummaryBuilder;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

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
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    #[arg(long, value_enum, default_value = "kd-scale")]
    pub y: YAxis,
    /// Smallest and largest T_b (s); log-spaced, rounded to multiples of t_m_s.
    #[arg(long, default_value_t = 0.001)]
    pub tb_min: f64,
    #[arg(long, default_value_t = 1.0)]
    pub tb_max: f64,
    #[arg(long, default_value_t = 8)]
    pub x_steps: usize,
    /// Range of the y parameter (kd scale, or delay in ms); linear.
    #[arg(long, default_value_t = 0.25)]
    pub y_min: f64,
    #[arg(long, default_value_t = 2.0)]
    pub y_max: f64,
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

#[derive(Serialize)]
struct SweepOutput {
    scenario: String,
    x_label: String,
    y_label: String,
    x: Vec<f64>,
    y: Vec<f64>,
    pc_off: Vec<SweepCell>,
    pc_on: Vec<SweepCell>,
    /// With `--budget`: the PC on the spring budget; `null` when not run.
    pc_budget: Option<Vec<SweepCell>>,
}

fn grid_x(a: &SweepArgs, t_m: f64) -> Result<Vec<f64>> {
    if !(a.tb_min > 0.0 && a.tb_max >= a.tb_min && a.tb_max.is_finite()) || a.x_steps == 0 {
        bail!("--tb-min/--tb-max/--x-steps: need 0 < tb-min <= tb-max and at least one step");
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
        bail!("--y-min/--y-max/--y-steps: need y-min <= y-max and at least one step");
    }
    if matches!(a.y, YAxis::KdScale) && a.y_min < 0.0 {
        bail!("--y-min: a damping scale must be >= 0");
    }
    if matches!(a.y, YAxis::BaseDelay) && a.y_min < 0.0 {
        bail!("--y-min: a delay must be >= 0 ms");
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

/// One cell: run the scenario with `T_b = x` and the y parameter, judge it.
fn cell(
    base: &ScenarioFile,
    path: &Path,
    axis: YAxis,
    x: f64,
    y: f64,
    pc: PcVariant,
) -> Result<SweepCell> {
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
    let setup = Setup::new(f, path)?;
    let mut b = SummaryBuilder::new(setup.file.duration_s, setup.file.verdict.settle_window_s);
    let outcome = sim::run(&setup, |t| {
        b.add(t);
        Ok::<(), std::convert::Infallible>(())
    })
    .unwrap_or_else(|never| match never {});
    let s = b.finish(&setup.file.name, &setup.file.verdict, outcome.trip, 0.0);
    let rule = &setup.file.verdict;
    let judge = |e: &sim::ErrorSummary, stopped: bool| {
        let (ip, ir) = (
            e.initial_pos.max(rule.floor_pos_m),
            e.initial_rot.max(rule.floor_rot_rad),
        );
        if stopped {
            (e.max_pos / ip).max(e.max_rot / ir)
        } else {
            (e.settled_pos / ip).max(e.settled_rot / ir)
        }
    };
    let stopped = s.stopped.is_some();
    Ok(SweepCell {
        verdict: match s.verdict {
            sim::Verdict::Converged => Verdict::Converged,
            sim::Verdict::Bounded => Verdict::Bounded,
            sim::Verdict::Diverged => Verdict::Diverged,
        },
        final_error: judge(&s.base_error, stopped).max(judge(&s.ee_error, stopped)),
    })
}

pub fn sweep(a: &SweepArgs) -> Result<()> {
    let setup = Setup::load(&a.scenario)?;
    let mut file = setup.file.clone();
    if let Some(d) = a.duration {
        file.duration_s = d;
    }
    let xs = grid_x(a, file.t_m_s)?;
    let ys = grid_y(a)?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create the output folder", a.out.display()))?;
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
        .flat_map(|pc| (0..xs.len() * ys.len()).map(move |i| (i, pc)))
        .collect();
    let bar = ProgressBar::new(tasks.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {elapsed} elapsed, about {eta} left",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<SweepCell>>>> =
        Mutex::new((0..tasks.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                loop {
                    let t = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&(i, pc)) = tasks.get(t) else { break };
                    let (x, y) = (xs[i % xs.len()], ys[i / xs.len()]);
                    let r = cell(&file, &setup.path, a.y, x, y, pc);
                    if let Ok(mut v) = results.lock() {
                        v[t] = Some(r);
                    }
                    bar.inc(1);
                }
            });
        }
    });
    bar.finish_and_clear();
    let results = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a sweep worker panicked"))?;
    let mut cells = Vec::with_capacity(results.len());
    for r in results {
        cells.push(r.context("a sweep run did not report")??);
    }
    let n = xs.len() * ys.len();
    let (x_label, y_label) = (
        "T_b [s]".to_string(),
        match a.y {
            YAxis::KdScale => "base kd scale [-]".to_string(),
            YAxis::BaseDelay => "base command delay [ms]".to_string(),
        },
    );
    let out = SweepOutput {
        scenario: file.name.clone(),
        x_label: x_label.clone(),
        y_label: y_label.clone(),
        x: xs.clone(),
        y: ys.clone(),
        pc_off: cells[..n].to_vec(),
        pc_on: cells[n..2 * n].to_vec(),
        pc_budget: a.budget.then(|| cells[2 * n..].to_vec()),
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
        report::render_sweep(&grid, &format!("{}: {title}", file.name), &path)
            .with_context(|| format!("{}: drawing", path.display()))?;
        println!("{}", path.display());
    }
    let json_path = a.out.join("sweep.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&out)?)
        .with_context(|| format!("{}: cannot write", json_path.display()))?;
    println!("{}", json_path.display());
    Ok(())
}
