//! Figures of a Monte Carlo campaign: a histogram of an outcome, the outcome against a
//! parameter (one dot per run, coloured by verdict), and a share per bin of each parameter.
//! The caller computes what is drawn (the `campaign` crate's statistics); this only draws.

use std::path::Path;

use plotters::prelude::*;

use crate::error::ReportError;
use crate::font::FAMILY;
use crate::png_backend::PngBackend;
use crate::time_panel::DrawResult;

/// Image size of each campaign figure.
pub const CAMPAIGN_FIGURE_SIZE: (u32, u32) = (1200, 800);

/// One run's dot: `x`, `y`, and whether it converged (green), or not (orange), or diverged or
/// failed (red).
#[derive(Clone, Copy, Debug)]
pub struct RunDot {
    pub x: f64,
    pub y: f64,
    pub class: DotClass,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DotClass {
    Converged,
    Bounded,
    Diverged,
}

fn colour(c: DotClass) -> RGBColor {
    match c {
        DotClass::Converged => RGBColor(44, 160, 44),
        DotClass::Bounded => RGBColor(240, 170, 30),
        DotClass::Diverged => RGBColor(200, 35, 35),
    }
}

fn draw_err(path: &Path) -> impl Fn(Box<dyn std::error::Error>) -> ReportError + '_ {
    move |e| ReportError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// The range of the finite values, widened a little (and made non-empty).
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-12)
    };
    (lo - pad, hi + pad)
}

/// A histogram of `values` (finite ones) in `bins` equal bins.
pub fn render_histogram(
    path: &Path,
    title: &str,
    x_label: &str,
    values: &[f64],
    bins: usize,
) -> Result<(), ReportError> {
    let backend = PngBackend::new(path, CAMPAIGN_FIGURE_SIZE)?;
    histogram(backend, title, x_label, values, bins.max(1)).map_err(draw_err(path))
}

fn histogram(
    b: PngBackend<'_>,
    title: &str,
    x_label: &str,
    values: &[f64],
    bins: usize,
) -> DrawResult {
    let root = b.into_drawing_area();
    root.fill(&WHITE)?;
    let (lo, hi) = span(values.iter().copied());
    let w = (hi - lo) / bins as f64;
    let mut counts = vec![0u64; bins];
    for v in values.iter().filter(|v| v.is_finite()) {
        counts[(((v - lo) / w) as usize).min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.08;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(lo..hi, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc("runs")
        .label_style((FAMILY, 16))
        .draw()?;
    chart.draw_series(counts.iter().enumerate().map(|(k, &n)| {
        let x0 = lo + k as f64 * w;
        Rectangle::new(
            [(x0, 0.0), (x0 + w, n as f64)],
            RGBColor(70, 110, 180).filled(),
        )
    }))?;
    root.present()?;
    Ok(())
}

/// `y` against `x`, one dot per run coloured by its verdict.
pub fn render_scatter(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    dots: &[RunDot],
) -> Result<(), ReportError> {
    let backend = PngBackend::new(path, CAMPAIGN_FIGURE_SIZE)?;
    scatter(backend, title, x_label, y_label, dots).map_err(draw_err(path))
}

fn scatter(
    b: PngBackend<'_>,
    title: &str,
    x_label: &str,
    y_label: &str,
    dots: &[RunDot],
) -> DrawResult {
    let root = b.into_drawing_area();
    root.fill(&WHITE)?;
    let (x0, x1) = span(dots.iter().map(|d| d.x));
    let (y0, y1) = span(dots.iter().map(|d| d.y));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FAMILY, 16))
        .draw()?;
    for class in [DotClass::Converged, DotClass::Bounded, DotClass::Diverged] {
        let label = match class {
            DotClass::Converged => "converged",
            DotClass::Bounded => "bounded",
            DotClass::Diverged => "diverged or failed",
        };
        let c = colour(class);
        chart
            .draw_series(
                dots.iter()
                    .filter(|d| d.class == class && d.x.is_finite() && d.y.is_finite())
                    .map(|d| Circle::new((d.x, d.y), 4, c.filled())),
            )?
            .label(label)
            .legend(move |(x, y)| Circle::new((x, y), 5, c.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font((FAMILY, 16))
        .draw()?;
    root.present()?;
    Ok(())
}

/// One parameter's bins: `(low, high, share, runs)` per bin.
#[derive(Clone, Debug)]
pub struct BinnedShare {
    pub label: String,
    pub bins: Vec<(f64, f64, f64, u64)>,
}

/// A panel per parameter: the share (0 to 1) of runs per bin of its value.
pub fn render_binned_shares(
    path: &Path,
    title: &str,
    share_label: &str,
    panels: &[BinnedShare],
) -> Result<(), ReportError> {
    let backend = PngBackend::new(path, CAMPAIGN_FIGURE_SIZE)?;
    binned(backend, title, share_label, panels).map_err(draw_err(path))
}

fn binned(b: PngBackend<'_>, title: &str, share_label: &str, panels: &[BinnedShare]) -> DrawResult {
    let root = b.into_drawing_area();
    root.fill(&WHITE)?;
    let body = root.titled(title, (FAMILY, 24))?;
    let n = panels.len().max(1);
    let cols = n.min(3);
    let rows = n.div_ceil(cols);
    let areas = body.split_evenly((rows, cols));
    for (p, area) in panels.iter().zip(areas) {
        let (x0, x1) = span(p.bins.iter().flat_map(|b| [b.0, b.1]));
        let mut chart = ChartBuilder::on(&area)
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, 0.0..1.05)?;
        chart
            .configure_mesh()
            .x_desc(p.label.as_str())
            .y_desc(share_label)
            .x_labels(4)
            .label_style((FAMILY, 12))
            .draw()?;
        chart.draw_series(
            p.bins
                .iter()
                .filter(|b| b.3 > 0)
                .map(|b| Rectangle::new([(b.0, 0.0), (b.1, b.2)], RGBColor(70, 110, 180).filled())),
        )?;
    }
    root.present()?;
    Ok(())
}
