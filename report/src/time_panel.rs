//! One panel of a time-history figure: several labelled traces over a shared
//! time range, with a legend beside the plot (never over the data), readable
//! ticks and light grid lines.
//!
//! Shared by every run figure so that they all look alike.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::font::FAMILY;
use crate::png_backend::PngBackend;
use crate::tick_format::tick_label;

/// Width of the legend strip right of each panel (px).
const LEGEND_WIDTH: u32 = 76;

/// Error type of drawing calls on a bitmap; converted to `ReportError::Draw` by callers.
pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// One line of a panel.
pub(crate) struct Trace<'a> {
    /// Legend text.
    pub label: &'a str,
    /// Line colour.
    pub color: RGBColor,
    /// Finite points, ordered by time.
    pub points: &'a [(f64, f64)],
}

/// Text of a panel.
pub(crate) struct PanelText<'a> {
    /// Caption above the panel.
    pub caption: &'a str,
    /// y axis description (quantity and unit).
    pub y_desc: &'a str,
    /// x axis description; `None` on panels that are not on the bottom row.
    pub x_desc: Option<&'a str>,
}

/// Draws `traces` into `area` with x spanning `t_range`.
pub(crate) fn draw_time_panel(
    area: &DrawingArea<PngBackend<'_>, Shift>,
    text: &PanelText<'_>,
    t_range: (f64, f64),
    traces: &[Trace<'_>],
) -> DrawResult {
    let (t0, t1) = t_range;
    let (lo, hi) = value_range(traces);
    // The legend goes in a strip right of the plot, never over the data.
    let (w, _) = area.dim_in_pixel();
    let (plot_area, legend_area) = area.split_horizontally(w.saturating_sub(LEGEND_WIDTH));
    let area = &plot_area;
    let mut chart = ChartBuilder::on(area)
        .caption(text.caption, (FAMILY, 20))
        .margin(8)
        .margin_right(22)
        .x_label_area_size(if text.x_desc.is_some() { 48 } else { 28 })
        .y_label_area_size(78)
        .build_cartesian_2d(t0..t1, lo..hi)?;

    let x_fmt = |v: &f64| tick_label(*v, t0, t1);
    let y_fmt = |v: &f64| tick_label(*v, lo, hi);
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(8)
        .y_labels(7)
        .max_light_lines(0)
        .bold_line_style(RGBColor(228, 228, 228))
        .axis_style(RGBColor(90, 90, 90))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .y_desc(text.y_desc)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16));
    if let Some(x_desc) = text.x_desc {
        mesh.x_desc(x_desc);
    }
    mesh.draw()?;

    for trace in traces {
        chart.draw_series(LineSeries::new(
            trace.points.iter().copied(),
            trace.color.stroke_width(2),
        ))?;
    }
    draw_legend(&legend_area, traces)?;

    if traces.iter().all(|t| t.points.is_empty()) {
        let style = TextStyle::from((FAMILY, 18).into_font())
            .color(&RGBColor(120, 120, 120))
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart.draw_series(std::iter::once(Text::new(
            "no finite data",
            ((t0 + t1) / 2.0, (lo + hi) / 2.0),
            style,
        )))?;
    }
    Ok(())
}

/// Draws `traces` into `area` on a logarithmic y axis: only their positive values (a
/// magnitude that is exactly 0 has no place on it), the range from the smallest to the
/// largest with a little headroom either way.
pub(crate) fn draw_log_time_panel(
    area: &DrawingArea<PngBackend<'_>, Shift>,
    text: &PanelText<'_>,
    t_range: (f64, f64),
    traces: &[Trace<'_>],
) -> DrawResult {
    let (t0, t1) = t_range;
    let positive: Vec<Vec<(f64, f64)>> = traces
        .iter()
        .map(|t| t.points.iter().copied().filter(|&(_, v)| v > 0.0).collect())
        .collect();
    let (lo, hi) = log_range(positive.iter().flatten().map(|&(_, v)| v));
    let (w, _) = area.dim_in_pixel();
    let (plot_area, legend_area) = area.split_horizontally(w.saturating_sub(LEGEND_WIDTH));
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(text.caption, (FAMILY, 20))
        .margin(8)
        .margin_right(22)
        .x_label_area_size(if text.x_desc.is_some() { 48 } else { 28 })
        .y_label_area_size(78)
        .build_cartesian_2d(t0..t1, (lo..hi).log_scale())?;
    let x_fmt = |v: &f64| tick_label(*v, t0, t1);
    let y_fmt = |v: &f64| format!("{v:.0e}");
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(8)
        .y_labels(8)
        .max_light_lines(0)
        .bold_line_style(RGBColor(228, 228, 228))
        .axis_style(RGBColor(90, 90, 90))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .y_desc(text.y_desc)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 16));
    if let Some(x_desc) = text.x_desc {
        mesh.x_desc(x_desc);
    }
    mesh.draw()?;
    for (trace, pts) in traces.iter().zip(&positive) {
        chart.draw_series(LineSeries::new(
            pts.iter().copied(),
            trace.color.stroke_width(2),
        ))?;
    }
    draw_legend(&legend_area, traces)?;
    if positive.iter().all(Vec::is_empty) {
        let style = TextStyle::from((FAMILY, 18).into_font())
            .color(&RGBColor(120, 120, 120))
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart.draw_series(std::iter::once(Text::new(
            "no positive data",
            ((t0 + t1) / 2.0, (lo * hi).sqrt()),
            style,
        )))?;
    }
    Ok(())
}

/// The legend strip: one swatch and label per trace, level with the plot's top.
fn draw_legend(
    legend_area: &DrawingArea<PngBackend<'_>, Shift>,
    traces: &[Trace<'_>],
) -> DrawResult {
    for (n, trace) in traces.iter().enumerate() {
        let y = 44 + 24 * i32::try_from(n).unwrap_or(0);
        legend_area.draw(&PathElement::new(
            vec![(4, y), (26, y)],
            trace.color.stroke_width(3),
        ))?;
        legend_area.draw(&Text::new(
            trace.label,
            (32, y - 8),
            (FAMILY, 15).into_font(),
        ))?;
    }
    Ok(())
}

/// A log axis' range over positive `values`: from the decade at or below the smallest to
/// the one at or above the largest; `(1e-9, 1)` when there is none; at least a decade wide.
pub(crate) fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi > 0.0) {
        return (1e-9, 1.0);
    }
    let lo = 10f64.powf(lo.log10().floor()).max(f64::MIN_POSITIVE);
    let mut hi = 10f64.powf(hi.log10().ceil()).min(f64::MAX / 10.0);
    if hi <= lo {
        hi = lo * 10.0;
    }
    (lo, hi)
}

/// y range covering every finite point with 5 % headroom; `(-1, 1)` when empty,
/// widened around a constant signal, and clamped so the span stays finite.
pub(crate) fn value_range(traces: &[Trace<'_>]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(_, v) in traces.iter().flat_map(|t| t.points.iter()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    padded(lo, hi)
}

/// Pads a `lo..=hi` data range for drawing (see [`value_range`]).
pub(crate) fn padded(lo: f64, hi: f64) -> (f64, f64) {
    const LIMIT: f64 = f64::MAX / 8.0;
    if !lo.is_finite() || !hi.is_finite() || lo > hi {
        return (-1.0, 1.0);
    }
    let (lo, hi) = (lo.max(-LIMIT), hi.min(LIMIT));
    if hi - lo <= f64::EPSILON * lo.abs().max(hi.abs()) || hi == lo {
        let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges() {
        assert_eq!(padded(f64::INFINITY, f64::NEG_INFINITY), (-1.0, 1.0));
        assert_eq!(padded(0.0, 0.0), (-1.0, 1.0));
        let (lo, hi) = padded(2.0, 2.0);
        assert!(lo < 2.0 && hi > 2.0);
        let (lo, hi) = padded(-f64::MAX, f64::MAX);
        assert!((hi - lo).is_finite());
        assert_eq!(padded(0.0, 10.0), (-0.5, 10.5));
    }

    #[test]
    fn log_ranges_are_whole_decades_over_the_positive_values() {
        assert_eq!(log_range([0.0, -1.0, f64::NAN].into_iter()), (1e-9, 1.0));
        let (lo, hi) = log_range([3e-7, 0.0, 0.12].into_iter());
        assert!(
            (lo - 1e-7).abs() < 1e-20 && (hi - 1.0).abs() < 1e-12,
            "{lo} {hi}"
        );
        let (lo, hi) = log_range([1e-3].into_iter());
        assert!(hi > lo && (hi / lo - 10.0).abs() < 1e-9, "{lo} {hi}");
    }
}
