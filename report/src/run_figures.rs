//! The paper's run figures drawn from `recording.csv`.
//!
//! * `fig_errors.png` — Figs. 2/3/10: base and end-effector pose errors (2×2).
//! * `fig_energy.png` — Figs. 7/9: observed energy, translation and rotation; below it the
//!   true energy absorbed through the base port (`e_true_*`) and the observer's gap to it.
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

/// Where a line's values come from.
#[derive(Clone, Copy)]
pub(crate) enum Source {
    /// A CSV column.
    Column(&'static str),
    /// The difference of two CSV columns, `a − b`.
    Difference(&'static str, &'static str),
}

pub(crate) struct PanelSpec {
    pub caption: &'static str,
    pub y_desc: &'static str,
    /// (values, legend label), one per line.
    pub series: [(Source, &'static str); 3],
}

use Source::{Column, Difference};

pub(crate) struct FigureSpec {
    pub file: &'static str,
    pub heading: &'static str,
    pub size: (u32, u32),
    pub grid: (usize, usize),
    pub panels: &'static [PanelSpec],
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
                    (Column("base_err_x_m"), "x"),
                    (Column("base_err_y_m"), "y"),
                    (Column("base_err_z_m"), "z"),
                ],
            },
            PanelSpec {
                caption: "Base orientation error",
                y_desc: "error [rad]",
                series: [
                    (Column("base_err_yaw_rad"), "yaw"),
                    (Column("base_err_pitch_rad"), "pitch"),
                    (Column("base_err_roll_rad"), "roll"),
                ],
            },
            PanelSpec {
                caption: "End-effector position error",
                y_desc: "error [m]",
                series: [
                    (Column("ee_err_x_m"), "x"),
                    (Column("ee_err_y_m"), "y"),
                    (Column("ee_err_z_m"), "z"),
                ],
            },
            PanelSpec {
                caption: "End-effector orientation error",
                y_desc: "error [rad]",
                series: [
                    (Column("ee_err_yaw_rad"), "yaw"),
                    (Column("ee_err_pitch_rad"), "pitch"),
                    (Column("ee_err_roll_rad"), "roll"),
                ],
            },
        ],
    },
    FigureSpec {
        file: "fig_energy.png",
        heading: "Energy through the base port",
        size: (1600, 1300),
        grid: (3, 2),
        panels: &[
            PanelSpec {
                caption: "Observed, translation",
                y_desc: "E_obs [J]",
                series: [
                    (Column("e_obs_x_J"), "x"),
                    (Column("e_obs_y_J"), "y"),
                    (Column("e_obs_z_J"), "z"),
                ],
            },
            PanelSpec {
                caption: "Observed, rotation",
                y_desc: "E_obs [J]",
                series: [
                    (Column("e_obs_rx_J"), "rx"),
                    (Column("e_obs_ry_J"), "ry"),
                    (Column("e_obs_rz_J"), "rz"),
                ],
            },
            PanelSpec {
                caption: "True (plant), translation",
                y_desc: "E_true [J]",
                series: [
                    (Column("e_true_x_J"), "x"),
                    (Column("e_true_y_J"), "y"),
                    (Column("e_true_z_J"), "z"),
                ],
            },
            PanelSpec {
                caption: "True (plant), rotation",
                y_desc: "E_true [J]",
                series: [
                    (Column("e_true_rx_J"), "rx"),
                    (Column("e_true_ry_J"), "ry"),
                    (Column("e_true_rz_J"), "rz"),
                ],
            },
            PanelSpec {
                caption: "Observer minus true, translation",
                y_desc: "E_obs - E_true [J]",
                series: [
                    (Difference("e_obs_x_J", "e_true_x_J"), "x"),
                    (Difference("e_obs_y_J", "e_true_y_J"), "y"),
                    (Difference("e_obs_z_J", "e_true_z_J"), "z"),
                ],
            },
            PanelSpec {
                caption: "Observer minus true, rotation",
                y_desc: "E_obs - E_true [J]",
                series: [
                    (Difference("e_obs_rx_J", "e_true_rx_J"), "rx"),
                    (Difference("e_obs_ry_J", "e_true_ry_J"), "ry"),
                    (Difference("e_obs_rz_J", "e_true_rz_J"), "rz"),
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
                series: [
                    (Column("f_pc_x_N"), "x"),
                    (Column("f_pc_y_N"), "y"),
                    (Column("f_pc_z_N"), "z"),
                ],
            },
            PanelSpec {
                caption: "Torque",
                y_desc: "torque [N m]",
                series: [
                    (Column("f_pc_rx_Nm"), "x"),
                    (Column("f_pc_ry_Nm"), "y"),
                    (Column("f_pc_rz_Nm"), "z"),
                ],
            },
        ],
    },
];

/// Every column [`render_run`] needs, time first, each once.
pub fn required_columns() -> Vec<&'static str> {
    columns_of(&FIGURES)
}

/// Every column `figs` need, time first, each once.
pub(crate) fn columns_of(figs: &[FigureSpec]) -> Vec<&'static str> {
    let mut cols = vec![TIME_COLUMN];
    let mut add = |c: &'static str| {
        if !cols.contains(&c) {
            cols.push(c);
        }
    };
    for fig in figs {
        for panel in fig.panels {
            for &(source, _) in &panel.series {
                match source {
                    Column(c) => add(c),
                    Difference(a, b) => {
                        add(a);
                        add(b);
                    }
                }
            }
        }
    }
    cols
}

/// For every line of every figure, in order, how to get its value from a row of
/// [`required_columns`]: the index of a column, or of two to subtract.
fn line_sources(columns: &[&str]) -> Vec<(usize, Option<usize>)> {
    line_sources_of(&FIGURES, columns)
}

/// [`line_sources`] for `figs`.
pub(crate) fn line_sources_of(
    figs: &[FigureSpec],
    columns: &[&str],
) -> Vec<(usize, Option<usize>)> {
    let at = |c: &str| columns.iter().position(|&x| x == c).unwrap_or(0);
    figs.iter()
        .flat_map(|f| f.panels.iter())
        .flat_map(|p| p.series.iter())
        .map(|&(source, _)| match source {
            Column(c) => (at(c), None),
            Difference(a, b) => (at(a), Some(at(b))),
        })
        .collect()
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
    let lines = line_sources(&columns);
    let mut decimator = MinMaxDecimator::new(lines.len(), MAX_BUCKETS);
    let mut values = vec![0.0; lines.len()];
    let csv = dir.join(RECORDING_FILE);
    let rows = read_columns(&csv, &columns, |row| {
        for (v, &(a, b)) in values.iter_mut().zip(&lines) {
            *v = b.map_or(row[a], |b| row[a] - row[b]);
        }
        decimator.push(row[0], &values);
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

pub(crate) fn draw_figure(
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
