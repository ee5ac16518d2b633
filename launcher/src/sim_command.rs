//! `launcher sim`: one scenario in one process, recorded.

use anyhow::{Context, Result};
use scenario::Setup;
use sim::{CsvRecorder, SummaryBuilder};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

/// Runs the scenario, writes `recording.csv`, `summary.json` and the figures into `out`, and
/// prints the summary. Exit status 0 whatever the verdict: a diverging scenario that diverges is
/// a successful run.
pub fn sim(scenario: &Path, out: &Path, figures: bool) -> Result<ExitCode> {
    let setup = Setup::load(scenario)?;
    std::fs::create_dir_all(out)
        .with_context(|| format!("{}: cannot create the output folder", out.display()))?;
    let csv_path = out.join("recording.csv");
    let file =
        File::create(&csv_path).with_context(|| format!("{}: cannot write", csv_path.display()))?;
    let mut recorder = CsvRecorder::new(
        BufWriter::with_capacity(1 << 20, file),
        setup.file.record.every,
    )
    .with_context(|| format!("{}: cannot write", csv_path.display()))?;
    let mut summary =
        SummaryBuilder::new(setup.file.duration_s, setup.file.verdict.settle_window_s);
    let span = tracing::info_span!("sim", node = "launcher", scenario = %setup.file.name);
    let _guard = span.enter();
    tracing::info!(ticks = setup.ticks, ratio = setup.ratio, "running");
    let start = Instant::now();
    let outcome = sim::run(&setup, |tick| {
        summary.add(tick);
        recorder.record(tick)
    })
    .with_context(|| format!("{}: cannot write", csv_path.display()))?;
    recorder
        .finish()
        .with_context(|| format!("{}: cannot write", csv_path.display()))?;
    let wall = start.elapsed().as_secs_f64();
    if let Some(trip) = &outcome.trip {
        tracing::warn!("{trip}; recording kept up to that point");
    }
    let summary = summary.finish(&setup.file.name, &setup.file.verdict, outcome.trip, wall);
    let json = serde_json::to_string_pretty(&summary)?;
    let summary_path = out.join("summary.json");
    std::fs::write(&summary_path, &json)
        .with_context(|| format!("{}: cannot write", summary_path.display()))?;
    if figures {
        report::render_run(out)
            .with_context(|| format!("{}: drawing the figures", out.display()))?;
    }
    println!("{json}");
    Ok(ExitCode::SUCCESS)
}
