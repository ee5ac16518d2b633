//! The grid of a stability map (`launcher sweep`): log-spaced `T_b` values (multiples of
//! `t_m_s`) by linear y values, each checked to make a valid scenario before anything runs.
//! Its errors name the command-line flag at fault, the way the sweep is asked for.

use crate::{CampaignError, PcVariant, YAxis, cell_file};
use scenario::Setup;

/// The most cells a map may have.
pub const MAX_CELLS: usize = 4096;

/// What the grid is asked to be (`launcher sweep`'s flags).
#[derive(Clone, Copy, Debug)]
pub struct GridSpec {
    pub y: YAxis,
    pub tb_min: f64,
    pub tb_max: f64,
    pub x_steps: usize,
    pub y_min: f64,
    pub y_max: f64,
    pub y_steps: usize,
}

/// The x (`T_b`) and y values of a map, and what y is.
pub struct Grid {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub y_label: String,
}

impl Grid {
    /// The number of cells.
    pub fn len(&self) -> usize {
        self.xs.len() * self.ys.len()
    }

    /// Whether the grid has no cell (never, once [`sweep_grid`] made it).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `(x, y)` of cell `i` (row-major: y outer, x inner).
    pub fn at(&self, i: usize) -> (f64, f64) {
        (self.xs[i % self.xs.len()], self.ys[i / self.xs.len()])
    }
}

fn usage(message: String) -> CampaignError {
    CampaignError::Usage(message)
}

/// The grid `spec` asks for on `setup`'s scenario, refused with the flag named when it is too
/// large, empty, or makes an invalid scenario (then the scenario's own error, blaming the flag).
pub fn sweep_grid(spec: &GridSpec, setup: &Setup) -> Result<Grid, CampaignError> {
    let file = setup.file();
    if spec.x_steps.saturating_mul(spec.y_steps) > MAX_CELLS {
        return Err(usage(format!(
            "--x-steps {} x --y-steps {}: {} cells per map; at most {MAX_CELLS}",
            spec.x_steps,
            spec.y_steps,
            spec.x_steps as u128 * spec.y_steps as u128
        )));
    }
    let xs = grid_x(spec, file.t_m_s)?;
    let ys = grid_y(spec, file.t_m_s)?;
    let y_label = match spec.y {
        YAxis::KdScale => "base kd scale [-]".to_string(),
        YAxis::BaseDelay => "base command delay [ms]".to_string(),
    };
    let cell_error = |e: scenario::ScenarioError, flag: String| {
        CampaignError::Cell(Box::new(e.blame_flag(flag)))
    };
    for &x in &xs {
        Setup::new(
            cell_file(file, spec.y, x, ys[0], PcVariant::On),
            setup.path(),
        )
        .map_err(|e| cell_error(e, format!("--tb-min/--tb-max: T_b = {x} s")))?;
    }
    for &y in &ys {
        Setup::new(
            cell_file(file, spec.y, xs[0], y, PcVariant::On),
            setup.path(),
        )
        .map_err(|e| cell_error(e, format!("--y-min/--y-max: {y_label} = {y}")))?;
    }
    Ok(Grid { xs, ys, y_label })
}

fn grid_x(a: &GridSpec, t_m: f64) -> Result<Vec<f64>, CampaignError> {
    if !(a.tb_min > 0.0 && a.tb_max >= a.tb_min && a.tb_max.is_finite()) || a.x_steps == 0 {
        return Err(usage(
            "--tb-min/--tb-max/--x-steps: need 0 < tb-min <= tb-max and at least one step".into(),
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

/// The y values; with `--y base-delay` each a whole number of fast periods `t_m_s` (the
/// simulation delays by whole periods), the ones that had to be rounded said so.
fn grid_y(a: &GridSpec, t_m: f64) -> Result<Vec<f64>, CampaignError> {
    let (y_min, y_max) = (a.y_min, a.y_max);
    if !(y_min.is_finite() && y_max >= y_min && y_max.is_finite()) || a.y_steps == 0 {
        return Err(usage(format!(
            "--y-min {y_min} --y-max {y_max} --y-steps {}: need y-min <= y-max and at least one \
             step",
            a.y_steps
        )));
    }
    if matches!(a.y, YAxis::KdScale) && y_min < 0.0 {
        return Err(usage(format!(
            "--y-min {y_min}: a damping scale must be >= 0"
        )));
    }
    if matches!(a.y, YAxis::BaseDelay) && y_min < 0.0 {
        return Err(usage(format!("--y-min {y_min}: a delay must be >= 0 ms")));
    }
    let n = a.y_steps;
    let mut ys: Vec<f64> = (0..n)
        .map(|i| {
            y_min
                + (y_max - y_min)
                    * if n == 1 {
                        0.0
                    } else {
                        i as f64 / (n - 1) as f64
                    }
        })
        .collect();
    if matches!(a.y, YAxis::BaseDelay) {
        let t_m_ms = t_m * 1e3;
        let periods = |y: f64| (y / t_m_ms).round();
        if y_max > 0.0 && periods(y_max) < 1.0 {
            return Err(usage(format!(
                "--y-max {y_max}: every delay is shorter than half a fast period (t_m_s = {t_m} \
                 s) and would be 0; the simulation delays by whole periods"
            )));
        }
        let rounded: Vec<f64> = ys.iter().map(|&y| periods(y) * t_m_ms).collect();
        let moved: Vec<String> = ys
            .iter()
            .zip(&rounded)
            .filter(|(y, r)| (*y - *r).abs() > 1e-9 * t_m_ms)
            .map(|(y, r)| format!("{y} -> {r}"))
            .collect();
        if !moved.is_empty() {
            tracing::warn!(
                "--y base-delay: the simulation delays by whole fast periods (t_m_s = {t_m} s); \
                 rounded (ms): {}",
                moved.join(", ")
            );
        }
        ys = rounded;
    }
    ys.dedup();
    Ok(ys)
}
