//! The paper's run figures drawn from `recording.csv`.
//!
//! * `fig_errors.png` — Figs. 2/3/10: base and end-effector pose errors (2×2).
//! * `fig_energy.png` — Figs. 7/9: observed energy, translation and rotation.
//! * `fig_pc.png` — Fig. 8: passivity-controller force and torque at the base.
//!
//! The file is read once; all series go through one [`MinMaxDecimator`], so
//! drawing cost does not depend on the recording length.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::csv_reader::read_columns;
use crate::decimate::MinMaxDecimator;
use crate::error::ReportError;
use crate::font::FAMILY;
use crate::png_backend::PngBackend;
use crate::time_panel::{DrawResult, PanelText, Trace, draw_time_panel};

/// Name of the recording inside a run directory.
pub const RECORDING_FILE: &str = "recording.csv";
/// Time column of the recording.
pub const TIME_COLUMN: &str = "t_s";
/// Upper bound on decimation buckets per series (about two per pixel column).
const MAX_BUCKETS: usize = 2048;

/// x, y, z colours (matplotlib's tab10 red, green, blue).
const COMPONENT_COLORS: [RGBColor; 3] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
];

struct PanelSpec {
    caption: &'static str,
    y_desc: &'static str,
    /// (CSV column, legend label), one per line.
    series: [(&'static str, &'static str); 3],
}

struct FigureSpec {
    file: &'static str,
    heading: &'static str,
    size: (u32, u32),
    grid: (usize, usize),
    panels: &'static [PanelSpec],
}

const FIGURES: [FigureSpec; 3] = [
    FigureSpec {
        file: "fig_errors.png",
        heading: "Pose errors",
        size: (1600, 1000),
        grid: (2, 2),
        panels: &[
            PanelSpec {
                caption: "Base position error",
                y_desc: "error [m]",
                series: [
                    ("base_err_x_m", "x"),
                    ("base_err_y_m", "y"),
                    ("base_err_z_m", "z"),
                ],
            },
            PanelSpec {
                caption: "Base orientation error",
                y_desc: "error [rad]",
                series: [
                    ("base_err_yaw_rad", "yaw"),
                    ("base_err_pitch_rad", "pitch"),
                    ("base_err_roll_rad", "roll"),
                ],
            },
            PanelSpec {
                caption: "End-effector position error",
                y_desc: "error [m]",
                series: [
                    ("ee_err_x_m", "x"),
                    ("ee_err_y_m", "y"),
                    ("ee_err_z_m", "z"),
                ],
            },
            PanelSpec {
                caption: "End-effector orientation error",
                y_desc: "error [rad]",
                series: [
                    ("ee_err_yaw_rad", "yaw"),
                    ("ee_err_pitch_rad", "pitch"),
                    ("ee_err_roll_rad", "roll"),
                ],
            },
        ],
    },
    FigureSpec {
        file: "fig_energy.png",
        heading: "Observed energy",
        size: (1200, 900),
        grid: (2, 1),
        panels: &[
            PanelSpec {
                caption: "Translation",
                y_desc: "E_obs [J]",
                series: [("e_obs_x_J", "x"), ("e_obs_y_J", "y"), ("e_obs_z_J", "z")],
            },
            PanelSpec {
                caption: "Rotation",
                y_desc: "E_obs [J]",
                series: [
                    ("e_obs_rx_J", "rx"),
                    ("e_obs_ry_J", "ry"),
                    ("e_obs_rz_J", "rz"),
                ],
            },
        ],
    },
    FigureSpec {
        file: "fig_pc.png",
        heading: "Passivity controller at the base",
        size: (1200, 900),
        grid: (2, 1),
        panels: &[
            PanelSpec {
                caption: "Force",
                y_desc: "force [N]",
                series: [("f_pc_x_N", "x"), ("f_pc_y_N", "y"), ("f_pc_z_N", "z")],
            },
            PanelSpec {
                caption: "Torque",
                y_desc: "torque [N m]",
                series: [
                    ("f_pc_rx_Nm", "x"),
                    ("f_pc_ry_Nm", "y"),
                    ("f_pc_rz_Nm", "z"),
                ],
            },
        ],
    },
];

/// Every column [`render_run`] needs, time first.
pub fn required_columns() -> Vec<&'static str> {
    let mut cols = vec![TIME_COLUMN];
    for fig in &FIGURES {
        for panel in fig.panels {
            cols.extend(panel.series.iter().map(|&(c, _)| c));
        }
    }
    cols
}

/// Same as [`render_run_titled`] with no run name in the headings.
pub fn render_run(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    render_run_titled(dir, "")
}

/// Reads `dir/recording.csv` and writes `fig_errors.png`, `fig_energy.png` and
/// `fig_pc.png` into `dir`, returning their paths in that order.
///
/// A non-empty `title` (e.g. the run name) is prefixed to each figure heading.
///
/// Non-finite samples (`NaN`, `±inf`) are **skipped**: the line joins the
/// neighbouring finite samples, and rows whose `t_s` is non-finite are dropped.
/// A series with no finite value yields empty axes marked "no finite data". A
/// recording with no data rows, or one cut short inside a row, is refused.
///
/// # Errors
/// Any CSV problem (missing file, missing column, bad number, short or
/// truncated row, no rows) or a drawing/encoding failure; see [`ReportError`].
pub fn render_run_titled(dir: &Path, title: &str) -> Result<Vec<PathBuf>, ReportError> {
    let columns = required_columns();
    let mut decimator = MinMaxDecimator::new(columns.len() - 1, MAX_BUCKETS);
    let csv = dir.join(RECORDING_FILE);
    let rows = read_columns(&csv, &columns, |row| {
        decimator.push(row[0], &row[1..]);
    })?;
    if rows == 0 {
        return Err(ReportError::NoRows { path: csv });
    }
    let t_range = match decimator.time_range() {
        None => (0.0, 1.0),
        Some((a, b)) if a == b => (a - 0.5, b + 0.5),
        Some(r) => r,
    };

    let mut written = Vec::with_capacity(FIGURES.len());
    let mut first_series = 0;
    for fig in &FIGURES {
        let path = dir.join(fig.file);
        let backend = PngBackend::new(&path, fig.size)?;
        draw_figure(fig, backend, &decimator, first_series, t_range, title).map_err(|e| {
            ReportError::Draw {
                path: path.clone(),
                message: e.to_string(),
            }
        })?;
        first_series += fig.panels.len() * 3;
        written.push(path);
    }
    Ok(written)
}

fn draw_figure(
    fig: &FigureSpec,
    backend: PngBackend<'_>,
    decimator: &MinMaxDecimator,
    first_series: usize,
    t_range: (f64, f64),
    title: &str,
) -> DrawResult {
    let root = backend.into_drawing_area();
    root.fill(&WHITE)?;
    let heading = if title.is_empty() {
        fig.heading.to_string()
    } else {
        format!("{title} — {}", fig.heading)
    };
    let body = root.titled(&heading, (FAMILY, 26))?;
    let (rows, cols) = fig.grid;
    for (i, (area, panel)) in body
        .split_evenly(fig.grid)
        .iter()
        .zip(fig.panels)
        .enumerate()
    {
        let points: Vec<Vec<(f64, f64)>> = (0..3)
            .map(|k| decimator.series(first_series + 3 * i + k))
            .collect();
        let traces: Vec<Trace<'_>> = panel
            .series
            .iter()
            .zip(&points)
            .zip(COMPONENT_COLORS)
            .map(|((&(_, label), pts), color)| Trace {
                label,
                color,
                points: pts,
            })
            .collect();
        let text = PanelText {
            caption: panel.caption,
            y_desc: panel.y_desc,
            x_desc: (i / cols + 1 == rows).then_some("time [s]"),
        };
        draw_time_panel(area, &text, t_range, &traces)?;
    }
    root.present()?;
    Ok(())
}
