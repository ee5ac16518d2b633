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
use crate::time_panel::{DrawResult, PanelText, Trace, draw_log_time_panel, draw_time_panel};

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
    /// The magnitude of a CSV column, `|a|` (for a log axis).
    Abs(&'static str),
}

/// How a line's value comes out of a row of the columns read: [`Source`] with the columns'
/// indices.
#[derive(Clone, Copy)]
pub(crate) enum LineSource {
    Column(usize),
    Difference(usize, usize),
    Abs(usize),
}

impl LineSource {
    pub(crate) fn value(self, row: &[f64]) -> f64 {
        match self {
            LineSource::Column(a) => row[a],
            LineSource::Difference(a, b) => row[a] - row[b],
            LineSource::Abs(a) => row[a].abs(),
        }
    }
}

pub(crate) struct PanelSpec {
    pub caption: &'static str,
    pub y_desc: &'static str,
    /// A logarithmic y axis (values at or below zero are not drawn): errors that converge
    /// to 1e-6 are a flat line at zero on a linear one.
    pub log: bool,
    /// (values, legend label), one per line.
    pub series: [(Source, &'static str); 3],
}

use Source::{Abs, Column, Difference};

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
        heading: "Pose errors (top: signed; bottom: magnitude, log scale)",
        size: (1600, 1900),
        grid: (4, 2),
        panels: &[
            PanelSpec {
                caption: "Base position error",
                y_desc: "error [m]",
                log: false,
                series: [
                    (Column("base_err_x_m"), "x"),
                    (Column("base_err_y_m"), "y"),
                    (Column("base_err_z_m"), "z"),
                ],
            },
            PanelSpec {
                caption: "Base orientation error",
                y_desc: "error [rad]",
                log: false,
                series: [
                    (Column("base_err_yaw_rad"), "yaw"),
                    (Column("base_err_pitch_rad"), "pitch"),
                    (Column("base_err_roll_rad"), "roll"),
                ],
            },
            PanelSpec {
                caption: "End-effector position error",
                y_desc: "error [m]",
                log: false,
                series: [
                    (Column("ee_err_x_m"), "x"),
                    (Column("ee_err_y_m"), "y"),
                    (Column("ee_err_z_m"), "z"),
                ],
            },
            PanelSpec {
                caption: "End-effector orientation error",
                y_desc: "error [rad]",
                log: false,
                series: [
                    (Column("ee_err_yaw_rad"), "yaw"),
                    (Column("ee_err_pitch_rad"), "pitch"),
                    (Column("ee_err_roll_rad"), "roll"),
                ],
            },
            PanelSpec {
                caption: "Base position error, magnitude",
                y_desc: "|error| [m]",
                log: true,
                series: [
                    (Abs("base_err_x_m"), "x"),
                    (Abs("base_err_y_m"), "y"),
                    (Abs("base_err_z_m"), "z"),
                ],
            },
            PanelSpec {
                caption: "Base orientation error, magnitude",
                y_desc: "|error| [rad]",
                log: true,
                series: [
                    (Abs("base_err_yaw_rad"), "yaw"),
                    (Abs("base_err_pitch_rad"), "pitch"),
                    (Abs("base_err_roll_rad"), "roll"),
                ],
            },
            PanelSpec {
                caption: "End-effector position error, magnitude",
                y_desc: "|error| [m]",
                log: true,
                series: [
                    (Abs("ee_err_x_m"), "x"),
                    (Abs("ee_err_y_m"), "y"),
                    (Abs("ee_err_z_m"), "z"),
                ],
            },
            PanelSpec {
                caption: "End-effector orientation error, magnitude",
                y_desc: "|error| [rad]",
                log: true,
                series: [
                    (Abs("ee_err_yaw_rad"), "yaw"),
                    (Abs("ee_err_pitch_rad"), "pitch"),
                    (Abs("ee_err_roll_rad"), "roll"),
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
                log: false,
                series: [
                    (Column("e_obs_x_J"), "x"),
                    (Column("e_obs_y_J"), "y"),
                    (Column("e_obs_z_J"), "z"),
                ],
            },
            PanelSpec {
                caption: "Observed, rotation",
                y_desc: "E_obs [J]",
                log: false,
                series: [
                    (Column("e_obs_rx_J"), "rx"),
                    (Column("e_obs_ry_J"), "ry"),
                    (Column("e_obs_rz_J"), "rz"),
                ],
            },
            PanelSpec {
                caption: "True (plant), translation",
                y_desc: "E_true [J]",
                log: false,
                series: [
                    (Column("e_true_x_J"), "x"),
                    (Column("e_true_y_J"), "y"),
                    (Column("e_true_z_J"), "z"),
                ],
            },
            PanelSpec {
                caption: "True (plant), rotation",
                y_desc: "E_true [J]",
                log: false,
                series: [
                    (Column("e_true_rx_J"), "rx"),
                    (Column("e_true_ry_J"), "ry"),
                    (Column("e_true_rz_J"), "rz"),
                ],
            },
            PanelSpec {
                caption: "Observer minus true, translation",
                y_desc: "E_obs - E_true [J]",
                log: false,
                series: [
                    (Difference("e_obs_x_J", "e_true_x_J"), "x"),
                    (Difference("e_obs_y_J", "e_true_y_J"), "y"),
                    (Difference("e_obs_z_J", "e_true_z_J"), "z"),
                ],
            },
            PanelSpec {
                caption: "Observer minus true, rotation",
                y_desc: "E_obs - E_true [J]",
                log: false,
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
                log: false,
                series: [
                    (Column("f_pc_x_N"), "x"),
                    (Column("f_pc_y_N"), "y"),
                    (Column("f_pc_z_N"), "z"),
                ],
            },
            PanelSpec {
                caption: "Torque",
                y_desc: "torque [N m]",
                log: false,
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
                    Column(c) | Abs(c) => add(c),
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
/// [`required_columns`].
fn line_sources(columns: &[&str]) -> Vec<LineSource> {
    line_sources_of(&FIGURES, columns)
}

/// [`line_sources`] for `figs`.
pub(crate) fn line_sources_of(figs: &[FigureSpec], columns: &[&str]) -> Vec<LineSource> {
    let at = |c: &str| columns.iter().position(|&x| x == c).unwrap_or(0);
    figs.iter()
        .flat_map(|f| f.panels.iter())
        .flat_map(|p| p.series.iter())
        .map(|&(source, _)| match source {
            Column(c) => LineSource::Column(at(c)),
            Difference(a, b) => LineSource::Difference(at(a), at(b)),
            Abs(c) => LineSource::Abs(at(c)),
        })
        .collect()
}

/// Same as [`render_run_titled`] with no run name in the headings.
pub fn render_run(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    render_run_titled(dir, "")
}

/// What the run's `summary.json` says of its passivity controller: `pc_enabled` (written by
/// `sim` and `run`), `None` for a folder without it.
fn pc_enabled(dir: &Path) -> Option<bool> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["pc_enabled"].as_bool()
}

/// The note on `fig_pc.png`'s heading: the PC off, or on and never acting (both draw flat
/// zero lines, which read the same without it).
fn pc_note(dir: &Path, decimator: &MinMaxDecimator, first_series: usize) -> Option<String> {
    let acted = (first_series..first_series + 6)
        .any(|i| decimator.series(i).iter().any(|&(_, v)| v != 0.0));
    match (pc_enabled(dir), acted) {
        (Some(false), _) => Some("PC off (passivity.enabled = false): no wrench".into()),
        (_, false) => Some("the PC applied no wrench".into()),
        _ => None,
    }
}

/// Reads `dir/recording.csv` and writes `fig_errors.png`, `fig_energy.png` and
/// `fig_pc.png` into `dir`, returning their paths in that order.
///
/// A non-empty `title` (e.g. the run name) is prefixed to each figure heading.
///
/// Non-finite samples (`NaN`, `±inf`) are **skipped**: the line joins the
/// neighbouring finite samples, and rows whose `t_s` is non-finite are dropped.
/// A panel none of whose series has a finite value is left out of its figure (a run
/// through the hardware bridge does not measure the true energy); a figure with no panel of
/// data keeps them all, marked "no finite data". A recording with no data rows, or one cut
/// short inside a row, is refused.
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
        for (v, line) in values.iter_mut().zip(&lines) {
            *v = line.value(row);
        }
        decimator.push(row[0], &values);
    })?;
    if rows == 0 {
        return Err(ReportError::NoRows { path: csv });
    }
    let t_range = time_range(&decimator);

    let mut written = Vec::with_capacity(FIGURES.len());
    let mut first_series = 0;
    for fig in &FIGURES {
        let path = dir.join(fig.file);
        let note = (fig.file == "fig_pc.png")
            .then(|| pc_note(dir, &decimator, first_series))
            .flatten();
        let heading = heading(title, fig.heading, note.as_deref());
        draw_figure(fig, &path, &decimator, first_series, t_range, &heading)?;
        first_series += fig.panels.len() * 3;
        written.push(path);
    }
    Ok(written)
}

/// The time axis of every panel: the recording's span (widened when it is one instant).
pub(crate) fn time_range(decimator: &MinMaxDecimator) -> (f64, f64) {
    match decimator.time_range() {
        None => (0.0, 1.0),
        Some((a, b)) if a == b => (a - 0.5, b + 0.5),
        Some(r) => r,
    }
}

/// `TITLE — HEADING (NOTE)`, the parts that are there.
pub(crate) fn heading(title: &str, heading: &str, note: Option<&str>) -> String {
    let mut h = if title.is_empty() {
        heading.to_string()
    } else {
        format!("{title} — {heading}")
    };
    if let Some(n) = note {
        h.push_str(&format!(" ({n})"));
    }
    h
}

/// The panels of `fig` drawn: those with a finite value in any series; all of them when
/// none has one (each then says "no finite data").
fn kept_panels(fig: &FigureSpec, decimator: &MinMaxDecimator, first_series: usize) -> Vec<usize> {
    let kept: Vec<usize> = (0..fig.panels.len())
        .filter(|&i| (0..3).any(|k| !decimator.series(first_series + 3 * i + k).is_empty()))
        .collect();
    if kept.is_empty() {
        (0..fig.panels.len()).collect()
    } else {
        kept
    }
}

/// Draws `fig` into `path`, its panels without data left out and its height cut to the rows
/// that remain.
pub(crate) fn draw_figure(
    fig: &FigureSpec,
    path: &Path,
    decimator: &MinMaxDecimator,
    first_series: usize,
    t_range: (f64, f64),
    heading: &str,
) -> Result<(), ReportError> {
    let kept = kept_panels(fig, decimator, first_series);
    let cols = fig.grid.1.min(kept.len()).max(1);
    let rows = kept.len().div_ceil(cols);
    // The heading strip (about 60 px) stays; the panels' share of the height scales.
    let size = if rows == fig.grid.0 {
        fig.size
    } else {
        let panel_h = (fig.size.1.saturating_sub(60)) / fig.grid.0 as u32;
        (fig.size.0, 60 + panel_h * rows as u32)
    };
    let backend = PngBackend::new(path, size)?;
    draw_panels(
        fig,
        backend,
        decimator,
        first_series,
        t_range,
        heading,
        (&kept, rows, cols),
    )
    .map_err(|e| ReportError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn draw_panels(
    fig: &FigureSpec,
    backend: PngBackend<'_>,
    decimator: &MinMaxDecimator,
    first_series: usize,
    t_range: (f64, f64),
    heading: &str,
    (kept, rows, cols): (&[usize], usize, usize),
) -> DrawResult {
    let root = backend.into_drawing_area();
    root.fill(&WHITE)?;
    let body = root.titled(heading, (FAMILY, 26))?;
    for (slot, (area, &i)) in body.split_evenly((rows, cols)).iter().zip(kept).enumerate() {
        let panel = &fig.panels[i];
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
            x_desc: (slot / cols + 1 == rows).then_some("time [s]"),
        };
        if panel.log {
            draw_log_time_panel(area, &text, t_range, &traces)?;
        } else {
            draw_time_panel(area, &text, t_range, &traces)?;
        }
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fig_pc_says_pc_off_or_that_it_never_acted() {
        let dir = std::env::temp_dir().join(format!("report_pc_note_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut d = MinMaxDecimator::new(6, 16);
        d.push(0.0, &[0.0; 6]);
        d.push(1.0, &[0.0; 6]);
        assert_eq!(
            pc_note(&dir, &d, 0).as_deref(),
            Some("the PC applied no wrench")
        );
        std::fs::write(dir.join("summary.json"), r#"{"pc_enabled": false}"#).unwrap();
        assert_eq!(
            pc_note(&dir, &d, 0).as_deref(),
            Some("PC off (passivity.enabled = false): no wrench")
        );
        std::fs::write(dir.join("summary.json"), r#"{"pc_enabled": true}"#).unwrap();
        let mut acting = MinMaxDecimator::new(6, 16);
        acting.push(0.0, &[0.0; 6]);
        acting.push(1.0, &[0.0, 2.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(pc_note(&dir, &acting, 0), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
