//! The grid of a map: log-spaced `T_b` values (multiples of `t_m_s`) by linear y values, each
//! checked to make a valid scenario before anything runs (a usage error naming the flag).

use super::{MAX_CELLS, SweepArgs, YAxis};
use anyhow::{Result, bail};
use campaign::{PcVariant, cell_file};
use runtime::usage::UsageError;
use scenario::Setup;

/// The x (`T_b`) and y values of a map, and what y is.
pub(super) struct Grid {
    pub(super) xs: Vec<f64>,
    pub(super) ys: Vec<f64>,
    pub(super) y_label: String,
}

impl Grid {
    /// The number of cells.
    pub(super) fn len(&self) -> usize {
        self.xs.len() * self.ys.len()
    }

    /// `(x, y)` of cell `i` (row-major: y outer, x inner).
    pub(super) fn at(&self, i: usize) -> (f64, f64) {
        (self.xs[i % self.xs.len()], self.ys[i / self.xs.len()])
    }
}

/// The grid the flags ask for, refused with the flag named when it is too large, empty, or
/// makes an invalid scenario.
pub(super) fn grid(a: &SweepArgs, setup: &Setup) -> Result<Grid> {
    let file = setup.file();
    if a.x_steps.saturating_mul(a.y_steps) > MAX_CELLS {
        bail!(UsageError(format!(
            "--x-steps {} x --y-steps {}: {} cells per map; at most {MAX_CELLS}",
            a.x_steps,
            a.y_steps,
            a.x_steps as u128 * a.y_steps as u128
        )));
    }
    let xs = grid_x(a, file.t_m_s)?;
    let ys = grid_y(a, file.t_m_s)?;
    let y_label = match a.y {
        YAxis::KdScale => "base kd scale [-]".to_string(),
        YAxis::BaseDelay => "base command delay [ms]".to_string(),
    };
    // Every x and every y of the grid makes a valid scenario (the error names the flag).
    for &x in &xs {
        Setup::new(
            cell_file(file, a.y.into(), x, ys[0], PcVariant::On),
            setup.path(),
        )
        .map_err(|e| e.blame_flag(format!("--tb-min/--tb-max: T_b = {x} s")))?;
    }
    for &y in &ys {
        Setup::new(
            cell_file(file, a.y.into(), xs[0], y, PcVariant::On),
            setup.path(),
        )
        .map_err(|e| e.blame_flag(format!("--y-min/--y-max: {y_label} = {y}")))?;
    }
    Ok(Grid { xs, ys, y_label })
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

/// The y values; with `--y base-delay` each a whole number of fast periods `t_m_s` (the
/// simulation delays by whole periods), the ones that had to be rounded said so.
fn grid_y(a: &SweepArgs, t_m: f64) -> Result<Vec<f64>> {
    let (y_min, y_max) = a.y_range();
    if !(y_min.is_finite() && y_max >= y_min && y_max.is_finite()) || a.y_steps == 0 {
        bail!(UsageError(format!(
            "--y-min {y_min} --y-max {y_max} --y-steps {}: need y-min <= y-max and at least one \
             step",
            a.y_steps
        )));
    }
    if matches!(a.y, YAxis::KdScale) && y_min < 0.0 {
        bail!(UsageError(format!(
            "--y-min {y_min}: a damping scale must be >= 0"
        )));
    }
    if matches!(a.y, YAxis::BaseDelay) && y_min < 0.0 {
        bail!(UsageError(format!(
            "--y-min {y_min}: a delay must be >= 0 ms"
        )));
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
            bail!(UsageError(format!(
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
