//! `launcher sweep`: a stability map. A grid of simulations over the base period `T_b` and a
//! second parameter, with the passivity controller off and on, on all cores (each cell is
//! `campaign::cell`, on the campaign's pool).

mod pool;

use anyhow::{Context, Result};
use campaign::{SweepMaps, gather, sweep_tasks};
use runtime::signals;
use runtime::usage::UsageError;
use scenario::{Overrides, Setup};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The second axis of the map (`campaign::YAxis`, as the flag names it).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum YAxis {
    /// Scale factor on the base damping gains `base.kd`.
    KdScale,
    /// Delay of the base command on its way to the plant (ms), `channels.base_to_plant.delay_s`.
    BaseDelay,
}

impl From<YAxis> for campaign::YAxis {
    fn from(y: YAxis) -> Self {
        match y {
            YAxis::KdScale => campaign::YAxis::KdScale,
            YAxis::BaseDelay => campaign::YAxis::BaseDelay,
        }
    }
}

#[derive(Clone, Debug, clap::Args)]
pub struct SweepArgs {
    pub scenario: PathBuf,
    /// Output folder; default a fresh `out/<scenario>-sweep-<UTC time>/`. A folder that
    /// holds an earlier sweep is refused unless --force.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Remove the files of an earlier sweep in --out first (only the files this tool writes).
    #[arg(long)]
    pub force: bool,
    #[arg(long, value_enum, default_value = "kd-scale")]
    pub y: YAxis,
    /// Smallest and largest T_b (s); log-spaced, rounded to multiples of t_m_s.
    #[arg(long, default_value_t = 0.001, allow_negative_numbers = true)]
    pub tb_min: f64,
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub tb_max: f64,
    /// Number of T_b values (x-steps times y-steps at most 4096).
    #[arg(long, default_value_t = 8)]
    pub x_steps: usize,
    /// Range of the y parameter (kd scale, or delay in ms); linear. Default: 0.25 to 2 for
    /// kd-scale, 0 to 35 ms for base-delay (delays are whole fast periods; others are rounded
    /// to them, and the rounding is said).
    #[arg(long, allow_negative_numbers = true)]
    pub y_min: Option<f64>,
    #[arg(long, allow_negative_numbers = true)]
    pub y_max: Option<f64>,
    /// Number of y values.
    #[arg(long, default_value_t = 8)]
    pub y_steps: usize,
    /// Simulated time per run (s); default: the scenario's.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Worker threads; default: all cores.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Also run every cell with the PC on the spring energy budget (`budget = "spring"`,
    /// `sampling = "exact"`, `deficit = "threshold"`, `e0 = 0`) and draw `sweep_pc_budget.png`.
    #[arg(long)]
    pub budget: bool,
    /// Each map's error colours on its own range (by default the maps share one colour
    /// scale, so one colour is one error on every map).
    #[arg(long)]
    pub own_scales: bool,
}

impl SweepArgs {
    /// `--y-min`, `--y-max`, each defaulting to the y axis' own range.
    pub fn y_range(&self) -> (f64, f64) {
        let (lo, hi) = match self.y {
            YAxis::KdScale => (0.25, 2.0),
            YAxis::BaseDelay => (0.0, 35.0),
        };
        (self.y_min.unwrap_or(lo), self.y_max.unwrap_or(hi))
    }
}

/// The threads that may run at once here; 1 where that is not known.
fn all_cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Each map drawn (`sweep_pc_*.png`, the partial ones said so in the title), its path printed.
fn draw_maps(dir: &Path, name: &str, out: &SweepMaps, note: &str, shared: bool) -> Result<()> {
    let grids = out.grids();
    let range = shared
        .then(|| report::shared_error_range(grids.iter().map(|(_, g, _)| g)))
        .flatten();
    for (file, grid, title) in &grids {
        let path = dir.join(file);
        report::render_sweep_scaled(grid, &format!("{name}: {title}{note}"), &path, range)
            .with_context(|| format!("{}: drawing", path.display()))?;
        println!("{}", path.display());
    }
    Ok(())
}

/// Runs the map's cells, PC off, on (and on the spring budget with `--budget`), on all cores;
/// writes the maps and `sweep.json` into `--out`. Exit status 128 + the signal when one
/// stopped the sweep before the end (what is done is written, marked partial).
pub fn sweep(a: &SweepArgs) -> Result<ExitCode> {
    let overrides = Overrides {
        impair: Vec::new(),
        duration_s: a.duration,
    };
    let setup = Setup::load_with_overrides(&a.scenario, &overrides)?;
    let file = setup.file();
    let (y_min, y_max) = a.y_range();
    let spec = campaign::GridSpec {
        y: a.y.into(),
        tb_min: a.tb_min,
        tb_max: a.tb_max,
        x_steps: a.x_steps,
        y_min,
        y_max,
        y_steps: a.y_steps,
    };
    let grid = campaign::sweep_grid(&spec, &setup).map_err(|e| match e {
        campaign::CampaignError::Usage(m) => anyhow::Error::new(UsageError(m)),
        campaign::CampaignError::Cell(e) => anyhow::Error::new(*e),
        e => e.into(),
    })?;
    let n = grid.len();
    let dir = runtime::out_dir::prepare(
        a.out.as_deref(),
        &format!("{}-sweep", file.name),
        a.force,
        &runtime::out_dir::SWEEP_FILES,
    )?;
    signals::install().context("installing the SIGINT/SIGTERM handler")?;
    let jobs = a.jobs.unwrap_or_else(all_cores).max(1);
    let tasks = sweep_tasks(n, a.budget);
    let terminal = std::io::stderr().is_terminal();
    let bar = runtime::progress::count_bar(
        tasks.len() as u64,
        0,
        "{bar:40} {pos}/{len} runs, {elapsed} elapsed, about {eta} left",
        terminal,
    );
    tracing::info!(
        "sweep of {}: {n} cells, {} runs on {jobs} threads, into {}",
        file.name,
        tasks.len(),
        dir.display()
    );
    let results = pool::run_all(tasks.len(), jobs, &bar, !terminal, |t| {
        let (i, pc) = tasks[t];
        // A cell's scenario error stays the scenario's (bad usage, exit status 2).
        campaign::cell(file, setup.path(), a.y.into(), grid.at(i), pc).map_err(|e| match e {
            campaign::CampaignError::Cell(e) => anyhow::Error::new(*e),
            e => e.into(),
        })
    });
    runtime::progress::clear(&bar);
    let cells = gather(results?, &tasks, |i| grid.at(i))?;
    let runs_done = cells.iter().filter(|c| c.verdict.is_some()).count();
    let partial = runs_done < tasks.len();
    if partial {
        tracing::warn!(
            "interrupted: {runs_done} of {} runs done; writing what is done, marked partial",
            tasks.len()
        );
    }
    let out = SweepMaps {
        scenario: file.name.clone(),
        partial,
        runs_done,
        runs_total: tasks.len(),
        x_label: "T_b [s]".to_string(),
        y_label: grid.y_label.clone(),
        x: grid.xs.clone(),
        y: grid.ys.clone(),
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
    draw_maps(&dir, &file.name, &out, &note, !a.own_scales)?;
    let json_path = dir.join("sweep.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&out)?)
        .with_context(|| format!("{}: cannot write", json_path.display()))?;
    println!("{}", json_path.display());
    Ok(match signals::received() {
        Some(sig) if partial => ExitCode::from((128 + sig.clamp(1, 127)) as u8),
        _ => ExitCode::SUCCESS,
    })
}
