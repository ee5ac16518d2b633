//! Heat map of a two-parameter sweep: verdict (discrete colours + legend) on
//! the left, the worst settled error relative to its initial value (log colour
//! scale + colour bar) on the right.
//!
//! Both panels share the same cell layout ([`GridAxis`]) so a cell can be read
//! across; cells whose settled error was not measured (the guard stopped the
//! run) or is non-finite get their own grey, so a blow-up is never mistaken for
//! a large finite error; cells not run (an interrupted sweep) stay white.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::colormap::{text_color_on, viridis};
use crate::error::ReportError;
use crate::font::FAMILY;
use crate::grid_axis::GridAxis;
use crate::png_backend::PngBackend;
use crate::sweep::{SweepGrid, Verdict};
use crate::tick_format::compact;
use crate::ticked_range::TickedRange;
use crate::time_panel::DrawResult;

/// Image size of a sweep heat map.
pub const SWEEP_SIZE: (u32, u32) = (1600, 700);
/// Colour of a cell whose settled error is not measured, NaN or infinite.
const NON_FINITE: RGBColor = RGBColor(185, 185, 185);
/// Colour of a cell that was not run.
const NOT_RUN: RGBColor = RGBColor(255, 255, 255);
/// Width reserved right of each panel for its legend or colour bar.
const SIDE_WIDTH: u32 = 170;
const MAX_TICKS: usize = 12;

fn verdict_color(v: Option<Verdict>) -> RGBColor {
    match v {
        Some(Verdict::Converged) => RGBColor(44, 160, 44),
        Some(Verdict::Bounded) => RGBColor(240, 170, 30),
        Some(Verdict::Growing) => RGBColor(150, 60, 170),
        Some(Verdict::Diverged) => RGBColor(200, 35, 35),
        Some(Verdict::TooShort) => RGBColor(120, 160, 210),
        None => NOT_RUN,
    }
}

/// Log10 colour scale over the positive finite final errors.
struct LogScale {
    lo: f64,
    hi: f64,
}

impl LogScale {
    fn new(values: impl Iterator<Item = f64>) -> Self {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.filter(|v| v.is_finite() && *v > 0.0) {
            lo = lo.min(v.log10());
            hi = hi.max(v.log10());
        }
        if lo > hi {
            return Self { lo: -1.0, hi: 1.0 };
        }
        if hi - lo < 1e-9 {
            return Self {
                lo: lo - 0.5,
                hi: hi + 0.5,
            };
        }
        Self { lo, hi }
    }

    /// Colour of a final error; values `<= 0` clip to the bottom of the scale.
    fn color(&self, v: f64) -> RGBColor {
        if !v.is_finite() {
            NON_FINITE
        } else if v <= 0.0 {
            viridis(0.0)
        } else {
            viridis((v.log10() - self.lo) / (self.hi - self.lo))
        }
    }

    /// Tick positions (log10 units): whole decades when at least two fit, else five
    /// evenly spaced ticks.
    fn ticks(&self) -> Vec<f64> {
        let (a, b) = (self.lo.ceil() as i64, self.hi.floor() as i64);
        if b - a >= 1 {
            let step = ((b - a) as usize).div_ceil(8).max(1);
            (a..=b).step_by(step).map(|k| k as f64).collect()
        } else {
            (0..5)
                .map(|k| self.lo + (self.hi - self.lo) * f64::from(k) / 4.0)
                .collect()
        }
    }

    /// The tick labels: values `10^u`, with as many significant digits as it takes for
    /// neighbouring ticks to read differently (at most 6).
    fn tick_labels(&self) -> Vec<String> {
        let ticks = self.ticks();
        let label = |u: f64, sig: usize| {
            if (u - u.round()).abs() < 1e-9 {
                compact(10f64.powf(u.round()), 3)
            } else {
                compact(10f64.powf(u), sig)
            }
        };
        (2..=6)
            .map(|sig| ticks.iter().map(|&u| label(u, sig)).collect::<Vec<_>>())
            .find(|l| l.windows(2).all(|w| w[0] != w[1]))
            .unwrap_or_else(|| ticks.iter().map(|&u| label(u, 6)).collect())
    }

    /// The label of tick `u` (one of [`LogScale::ticks`]).
    fn label_of(&self, u: f64) -> String {
        let ticks = self.ticks();
        let labels = self.tick_labels();
        ticks
            .iter()
            .zip(labels)
            .min_by(|a, b| (a.0 - u).abs().total_cmp(&(b.0 - u).abs()))
            .map_or_else(|| compact(10f64.powf(u), 3), |(_, l)| l)
    }
}

/// Draws `grid` as a two-panel heat map PNG ([`SWEEP_SIZE`]) at `path`.
///
/// `title` heads the image ("Parameter sweep" when empty). Each axis is
/// logarithmic when its values are all positive and span more than one
/// decade, linear otherwise; ticks show the grid values. Final errors are
/// coloured on a log10 scale between the smallest and largest positive finite
/// values (values `<= 0` take the lowest colour), non-finite ones in grey;
/// cells large enough also print their value.
///
/// # Errors
/// [`ReportError::InvalidGrid`] when `cells.len() != x.len() * y.len()` or an
/// axis is empty, non-finite or not strictly increasing;
/// [`ReportError::Draw`] when drawing or writing the PNG fails.
pub fn render_sweep(grid: &SweepGrid, title: &str, path: &Path) -> Result<(), ReportError> {
    render_sweep_scaled(grid, title, path, None)
}

/// The smallest and largest positive finite settled error ratio of all `grids`: the colour
/// scale several maps share (see [`render_sweep_scaled`]); `None` when none has one.
pub fn shared_error_range<'a>(
    grids: impl IntoIterator<Item = &'a SweepGrid>,
) -> Option<(f64, f64)> {
    let mut range: Option<(f64, f64)> = None;
    for v in grids
        .into_iter()
        .flat_map(|g| g.cells.iter())
        .filter_map(|c| c.settled_error_ratio)
        .filter(|v| v.is_finite() && *v > 0.0)
    {
        range = Some(range.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))));
    }
    range
}

/// As [`render_sweep`], the error colours on `shared` (the range of
/// [`shared_error_range`] over the maps that are read side by side) instead of this map's own
/// range, so that one colour is one error on every map.
///
/// # Errors
/// As [`render_sweep`].
pub fn render_sweep_scaled(
    grid: &SweepGrid,
    title: &str,
    path: &Path,
    shared: Option<(f64, f64)>,
) -> Result<(), ReportError> {
    let invalid = |reason: String| ReportError::InvalidGrid {
        path: path.to_path_buf(),
        reason,
    };
    let gx = GridAxis::new(&grid.x).map_err(|r| invalid(format!("x: {r}")))?;
    let gy = GridAxis::new(&grid.y).map_err(|r| invalid(format!("y: {r}")))?;
    if grid.cells.len() != grid.x.len() * grid.y.len() {
        return Err(invalid(format!(
            "{} cells for {} x values by {} y values",
            grid.cells.len(),
            grid.x.len(),
            grid.y.len()
        )));
    }
    let backend = PngBackend::new(path, SWEEP_SIZE)?;
    draw(grid, &gx, &gy, title, shared, backend).map_err(|e| ReportError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn draw(
    grid: &SweepGrid,
    gx: &GridAxis,
    gy: &GridAxis,
    title: &str,
    shared: Option<(f64, f64)>,
    backend: PngBackend<'_>,
) -> DrawResult {
    let root = backend.into_drawing_area();
    root.fill(&WHITE)?;
    let heading = if title.is_empty() {
        "Parameter sweep"
    } else {
        title
    };
    let body = root.titled(heading, (FAMILY, 26))?;
    let half = body.dim_in_pixel().0 / 2;
    let (left, right) = body.split_horizontally(half);
    let (verdict_area, legend_area) = left.split_horizontally(half - SIDE_WIDTH);
    let (error_area, bar_area) = right.split_horizontally(half - SIDE_WIDTH);

    let labels = AxisLabels::new(grid, gx, gy);
    let verdict_of = |k: usize| verdict_color(grid.cells[k].verdict);
    draw_cells(&verdict_area, "Verdict", &labels, gx, gy, &verdict_of, None)?;
    draw_verdict_legend(&legend_area, grid)?;

    let ratio = |k: usize| grid.cells[k].settled_error_ratio.unwrap_or(f64::NAN);
    let scale = match shared {
        Some((lo, hi)) => LogScale::new([lo, hi].into_iter()),
        None => LogScale::new((0..grid.cells.len()).map(ratio)),
    };
    let error_of = |k: usize| {
        if grid.cells[k].verdict.is_none() {
            NOT_RUN
        } else {
            scale.color(ratio(k))
        }
    };
    let text_of = |k: usize| match (grid.cells[k].verdict, grid.cells[k].settled_error_ratio) {
        (None, _) => String::new(),
        (Some(_), None) => "-".to_string(),
        (Some(_), Some(v)) => compact(v, 2),
    };
    draw_cells(
        &error_area,
        if shared.is_some() {
            "Worst settled error / initial (colours shared by the maps)"
        } else {
            "Worst settled error / initial"
        },
        &labels,
        gx,
        gy,
        &error_of,
        Some(&text_of),
    )?;
    draw_color_bar(&bar_area, &scale)?;
    root.present()?;
    Ok(())
}

/// Axis descriptions, with a log-scale note where it applies.
struct AxisLabels {
    x: String,
    y: String,
}

impl AxisLabels {
    fn new(grid: &SweepGrid, gx: &GridAxis, gy: &GridAxis) -> Self {
        let note = |label: &str, log: bool| {
            if log {
                format!("{label} (log scale)")
            } else {
                label.to_string()
            }
        };
        Self {
            x: note(&grid.x_label, gx.log),
            y: note(&grid.y_label, gy.log),
        }
    }
}

fn draw_cells(
    area: &DrawingArea<PngBackend<'_>, Shift>,
    caption: &str,
    labels: &AxisLabels,
    gx: &GridAxis,
    gy: &GridAxis,
    color_of: &dyn Fn(usize) -> RGBColor,
    text_of: Option<&dyn Fn(usize) -> String>,
) -> DrawResult {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, 20))
        .margin(10)
        .margin_right(16)
        .x_label_area_size(58)
        .y_label_area_size(84)
        .build_cartesian_2d(
            TickedRange::new(gx.range(), gx.ticks(MAX_TICKS)),
            TickedRange::new(gy.range(), gy.ticks(MAX_TICKS)),
        )?;
    let x_fmt = |u: &f64| gx.label(*u);
    let y_fmt = |u: &f64| gy.label(*u);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_desc(labels.x.as_str())
        .y_desc(labels.y.as_str())
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .axis_style(RGBColor(90, 90, 90))
        .draw()?;

    let nx = gx.edges.len() - 1;
    let ny = gy.edges.len() - 1;
    let cell = |i: usize, j: usize| {
        [
            (gx.edges[i], gy.edges[j]),
            (gx.edges[i + 1], gy.edges[j + 1]),
        ]
    };
    let all = || (0..ny).flat_map(move |j| (0..nx).map(move |i| (i, j)));
    chart.draw_series(
        all().map(|(i, j)| Rectangle::new(cell(i, j), color_of(j * nx + i).filled())),
    )?;
    chart.draw_series(all().map(|(i, j)| Rectangle::new(cell(i, j), WHITE.stroke_width(1))))?;

    // Print values only where they fit comfortably.
    let Some(text_of) = text_of else {
        return Ok(());
    };
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let (xr, yr) = (gx.range(), gy.range());
    let min_w = (0..nx).map(|i| gx.width(i)).fold(f64::INFINITY, f64::min) / (xr.end - xr.start)
        * f64::from(w);
    let min_h = (0..ny).map(|j| gy.width(j)).fold(f64::INFINITY, f64::min) / (yr.end - yr.start)
        * f64::from(h);
    if min_w < 58.0 || min_h < 22.0 {
        return Ok(());
    }
    chart.draw_series(all().map(|(i, j)| {
        let k = j * nx + i;
        let centre = (
            0.5 * (gx.edges[i] + gx.edges[i + 1]),
            0.5 * (gy.edges[j] + gy.edges[j + 1]),
        );
        let style = TextStyle::from((FAMILY, 13).into_font())
            .color(text_color_on(color_of(k)))
            .pos(Pos::new(HPos::Center, VPos::Center));
        Text::new(text_of(k), centre, style)
    }))?;
    Ok(())
}

fn draw_verdict_legend(area: &DrawingArea<PngBackend<'_>, Shift>, grid: &SweepGrid) -> DrawResult {
    let (_, h) = area.dim_in_pixel();
    let top = i32::try_from(h / 2).unwrap_or(0) - 60;
    area.draw(&Text::new("verdict", (8, top), (FAMILY, 16)))?;
    let not_run = grid.cells.iter().any(|c| c.verdict.is_none());
    // The three classic verdicts always; `growing` and `too_short` where a cell has them.
    let shown = Verdict::ALL
        .into_iter()
        .filter(|v| {
            !matches!(v, Verdict::Growing | Verdict::TooShort)
                || grid.cells.iter().any(|c| c.verdict == Some(*v))
        })
        .map(Some)
        .chain(not_run.then_some(None));
    for (n, v) in shown.enumerate() {
        let y = top + 30 + 30 * i32::try_from(n).unwrap_or(0);
        let count = grid.cells.iter().filter(|c| c.verdict == v).count();
        let (color, v) = (verdict_color(v), v.map_or("not run", Verdict::as_str));
        area.draw(&Rectangle::new([(8, y), (30, y + 20)], color.filled()))?;
        area.draw(&Rectangle::new(
            [(8, y), (30, y + 20)],
            RGBColor(90, 90, 90).stroke_width(1),
        ))?;
        area.draw(&Text::new(
            format!("{v} ({count})"),
            (38, y + 2),
            (FAMILY, 15),
        ))?;
    }
    Ok(())
}

fn draw_color_bar(area: &DrawingArea<PngBackend<'_>, Shift>, scale: &LogScale) -> DrawResult {
    let (_, h) = area.dim_in_pixel();
    let (bar, below) = area.split_vertically(h.saturating_sub(110));
    let mut chart = ChartBuilder::on(&bar)
        .caption("settled / initial", (FAMILY, 15))
        .margin_top(40)
        .margin_left(8)
        .margin_right(4)
        .set_label_area_size(LabelAreaPosition::Right, 64)
        .build_cartesian_2d(
            0.0..1.0,
            TickedRange::new(scale.lo..scale.hi, scale.ticks()),
        )?;
    let y_fmt = |u: &f64| scale.label_of(*u);
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&y_fmt)
        .label_style((FAMILY, 14))
        .axis_style(RGBColor(90, 90, 90))
        .draw()?;
    let steps = 200;
    let span = scale.hi - scale.lo;
    chart.draw_series((0..steps).map(|s| {
        let a = scale.lo + span * f64::from(s) / f64::from(steps);
        let b = scale.lo + span * f64::from(s + 1) / f64::from(steps);
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            viridis(f64::from(s) / f64::from(steps - 1)).filled(),
        )
    }))?;

    below.draw(&Rectangle::new([(8, 30), (38, 52)], NON_FINITE.filled()))?;
    below.draw(&Rectangle::new(
        [(8, 30), (38, 52)],
        RGBColor(90, 90, 90).stroke_width(1),
    ))?;
    below.draw(&Text::new("not measured", (46, 33), (FAMILY, 15)))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_scale() {
        let s = LogScale::new([1e-4, 1e-1, f64::NAN, 0.0, -3.0].into_iter());
        assert!((s.lo + 4.0).abs() < 1e-12 && (s.hi + 1.0).abs() < 1e-12);
        assert_eq!(s.ticks(), vec![-4.0, -3.0, -2.0, -1.0]);
        assert_eq!(s.color(f64::INFINITY), NON_FINITE);
        assert_eq!(s.color(0.0), viridis(0.0));
        assert_eq!(s.color(1e-1), viridis(1.0));
        let flat = LogScale::new([2.0, 2.0].into_iter());
        assert!(flat.hi > flat.lo);
        assert_eq!(flat.ticks().len(), 5);
        let none = LogScale::new(std::iter::empty());
        assert_eq!((none.lo, none.hi), (-1.0, 1.0));
        // Ratios close together: every tick reads differently (not "0.82" five times).
        let close = LogScale::new([0.8150, 0.8155, 0.8240].into_iter());
        let labels = close.tick_labels();
        assert_eq!(labels.len(), 5);
        assert!(labels.windows(2).all(|w| w[0] != w[1]), "{labels:?}");
    }
}
