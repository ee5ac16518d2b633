//! `launcher sim`: one scenario in one process, recorded.

use anyhow::{Context, Result};
use runtime::live::view::LiveView;
use runtime::out_dir;
use scenario::{Overrides, Setup};
use serde_json::Value;
use sim::{Failure, RunEnd, RunFiles};
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

/// What `launcher sim` was asked to do.
pub struct SimOptions<'a> {
    pub scenario: &'a Path,
    /// `None`: a fresh folder under `out/`.
    pub out: Option<&'a Path>,
    pub force: bool,
    pub figures: bool,
    pub overrides: Overrides,
    /// `--live`, `--pace`.
    pub view: crate::view_args::View,
}

/// Runs the scenario, writes `recording.csv`, `recording.mcap`, `summary.json` and the figures
/// into the output folder, and prints the summary. Exit status from the verdict
/// (`sim::exit_status`): 0 for a finished run whatever the verdict, 130/143 when SIGINT/SIGTERM
/// stopped it (files finished, verdict `interrupted`), 1 for a failed run.
pub fn sim(o: &SimOptions) -> Result<ExitCode> {
    let setup = Setup::load_with_overrides(o.scenario, &o.overrides)?;
    for w in &setup.model().nonphysical_inertia {
        tracing::warn!(
            "{}: {w}; loaded as `accept_nonphysical_inertia` asks",
            o.scenario.display()
        );
    }
    let out = out_dir::prepare(o.out, setup.name(), o.force, &out_dir::RUN_FILES)?;
    let out = out.as_path();
    let mut files =
        RunFiles::create_streaming(out, &setup, o.view.live.is_some()).with_context(|| {
            format!(
                "--out {}: cannot create the output folder or write in it",
                out.display()
            )
        })?;
    let mut live = start_live(&o.view, &files, &setup)?;
    let span = tracing::info_span!("sim", node = "launcher", scenario = %setup.name());
    let _guard = span.enter();
    tracing::info!(ticks = setup.ticks(), ratio = setup.ratio(), out = %out.display(), "running");
    // SIGINT or SIGTERM ends the run before the next period with its files finished (CSV
    // flushed, MCAP indexed, summary of the periods run), as `launcher run` does.
    runtime::signals::install().context("installing the SIGINT/SIGTERM handler")?;
    // `--live-wait`: the first period waits for a viewer (a signal meanwhile ends the wait, and
    // the run stops before its first period).
    if let (Some(l), Some(limit)) = (&mut live, o.view.live_wait) {
        l.wait_for_viewer(limit);
    }
    // Paced from here: the first period's deadline is now, not before the wait.
    let mut pacer = o.view.pace.map(runtime::pace::Pacer::new);
    let start = Instant::now();
    // A recording that cannot be written (a full disk) ends the run at that period; the
    // summary says so (sim::summary_room keeps its room), then the error names the file.
    let mut recording_error: Option<std::io::Error> = None;
    let failed = std::cell::Cell::new(false);
    let outcome = sim::run_until(
        &setup,
        || runtime::signals::stopped() || failed.get(),
        |tick| {
            if let Err(e) = files.add(tick) {
                failed.set(true);
                recording_error.get_or_insert(e);
                return Ok(());
            }
            if let Some(p) = &mut pacer {
                p.wait_until(tick.state.t_s);
            }
            Ok::<(), std::io::Error>(())
        },
    )?;
    let wall = start.elapsed().as_secs_f64();
    // The stream's last periods reach the viewer before the server stops.
    if let Some(l) = &mut live {
        l.note_threads(&files);
    }
    if let Err(e) = files.finish_mcap() {
        recording_error.get_or_insert(e);
    }
    let live = live.map_or(Value::Null, LiveView::stop);
    let mut end = run_end(&outcome, &files);
    if let Some(e) = &recording_error {
        end.interrupted = None;
        end.failure.get_or_insert(Failure {
            node: "recorder".into(),
            reason: format!("cannot write the recording: {e}"),
            t_s: None,
            status: None,
            plant_stall_ms: None,
        });
    }
    let inputs = sim::inputs_report(&outcome.safe_events, &outcome.channels);
    let invocation = invocation(o);
    let (summary, json) = files.finish(
        &setup,
        end,
        wall,
        [
            ("inputs", inputs),
            ("invocation", invocation),
            ("live", live),
            ("pace", pacer.map_or(Value::Null, |p| p.report())),
            // For the figures (fig_pc.png says "PC off") and the reader.
            ("pc_enabled", Value::Bool(setup.file().passivity.enabled)),
        ],
    )?;
    if let Some(e) = recording_error {
        return Err(e.into());
    }
    let value: serde_json::Value = serde_json::from_str(&json)?;
    if o.figures {
        let title = sim::figure_title(&value);
        report::render_run_titled(out, &title)
            .with_context(|| format!("{}: drawing the figures", out.display()))?;
        report::render_tracking_titled(out, &title)
            .with_context(|| format!("{}: drawing the tracking figure", out.display()))?;
    }
    crate::summary_text::print(&value, &json, &out.join("summary.json"));
    eprintln!(
        "launcher: {}: {}; files in {}",
        setup.name(),
        sim::verdict_text(&value),
        out.display()
    );
    Ok(ExitCode::from(sim::exit_status(
        summary.verdict,
        runtime::signals::received(),
    )))
}

/// How the run ended (`sim::RunEnd`), said in the log as well.
fn run_end(outcome: &sim::Outcome, files: &RunFiles) -> RunEnd {
    let end = RunEnd {
        trip: outcome.trip.clone(),
        interrupted: outcome
            .interrupted
            .then(|| files.interruption(runtime::signals::received().unwrap_or(libc::SIGINT))),
        failure: Failure::from_safe_events(&outcome.safe_events),
    };
    if let Some(trip) = &end.trip {
        tracing::warn!("{trip}; recording kept up to that point");
    }
    if let Some(i) = &end.interrupted {
        tracing::warn!(
            "interrupted by {} at simulated t = {:.3} s; recording kept up to that point",
            i.signal,
            i.t_s
        );
    }
    end
}

/// The command line as run, for `summary.json`.
fn invocation(o: &SimOptions) -> Value {
    crate::provenance::invocation(
        o.scenario,
        serde_json::json!({
            "impair": o.overrides.impair,
            "duration_s": o.overrides.duration_s,
            "out": o.out.map(|p| p.display().to_string()),
            "force": o.force,
            "live": o.view.live.map(|a| a.to_string()),
            "pace": o.view.pace,
            "live_wait_s": o.view.live_wait,
        }),
    )
}

/// The WebSocket server on the recording's channels, when `--live` asks for it; its address on
/// stderr (`launcher: live at ws://...`), the line a viewer or a test waits for.
fn start_live(
    view: &crate::view_args::View,
    files: &RunFiles,
    setup: &Setup,
) -> Result<Option<LiveView>> {
    let (Some(addr), Some(context)) = (view.live, files.stream_context()) else {
        return Ok(None);
    };
    let live = LiveView::start(&context, addr, runtime::live::view::urdf_of(setup), None)?;
    eprintln!(
        "launcher: live at ws://{} (Foxglove: Open connection; the 3D panel's URDF: {})",
        live.addr(),
        runtime::live::view::URDF_URL
    );
    Ok(Some(live))
}
