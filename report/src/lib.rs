//! Figures of a simulation run and of a parameter sweep, as PNG files.
//!
//! * [`render_run`] / [`render_run_titled`] read a run directory's
//!   `recording.csv` (streamed, columns found by header name) and draw the
//!   paper's figures: pose errors (Figs. 2/3/10), observed energy (Figs. 7/9)
//!   and the passivity-controller wrench (Fig. 8).
//! * [`render_tracking_titled`] adds `fig_tracking.png`, reference against actual, when a
//!   reference moves (the tracking case).
//! * [`render_sweep`] draws a [`SweepGrid`] as a verdict / final-error heat map.
//! * [`render_histogram`], [`render_scatter`], [`render_binned_shares`]: a campaign's figures.
//!
//! Text uses an embedded font (Noto Sans), so no system font library is needed.
//!
//! It must not know how a run was made: it reads a run's files (CSV, `summary.json`) and draws
//! them.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod campaign_figures;
mod colormap;
mod csv_reader;
mod decimate;
mod error;
mod font;
mod grid_axis;
mod png_backend;
mod run_figures;
mod sweep;
mod sweep_heatmap;
mod tick_format;
mod ticked_range;
mod time_panel;
mod tracking_figure;

pub use campaign_figures::{
    BinnedShare, CAMPAIGN_FIGURE_SIZE, DotClass, RunDot, render_binned_shares, render_histogram,
    render_scatter,
};
pub use csv_reader::read_columns;
pub use error::ReportError;
pub use run_figures::{
    RECORDING_FILE, TIME_COLUMN, render_run, render_run_titled, required_columns,
};
pub use sweep::{SweepCell, SweepGrid, Verdict};
pub use sweep_heatmap::{SWEEP_SIZE, render_sweep, render_sweep_scaled, shared_error_range};
pub use tracking_figure::render_tracking_titled;
