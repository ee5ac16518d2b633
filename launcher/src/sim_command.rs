//! `launcher sim`: one scenario in one process, recorded.

use anyhow::{Context, Result};
use scenario::Setup;
use sim::RunFiles;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

/// Runs the scenario, writes `recording.csv`, `summary.json` and the figures into `out`, and
/// prints the summary. Exit status 0 whatever the verdict: a diverging scenario that diverges is
/// a successful run.
pub fn sim(scenario: &Path, out: &Path, figures: bool) -> Result<ExitCode> {
    let setup = Setup::load(scenario)?;
    let mut files = RunFiles::create(out, &setup).with_context(|| {
        format!(
            "--out {}: cannot create the output folder or write in it",
            out.display()
        )
    })?;
    let span = tracing::info_span!("sim", node = "launcher", scenario = %setup.file.name);
    let _guard = span.enter();
    tracing::info!(ticks = setup.ticks, ratio = setup.ratio, "running");
    let start = Instant::now();
    let outcome = sim::run(&setup, |tick| files.add(tick))?;
    let wall = start.elapsed().as_secs_f64();
    if let Some(trip) = &outcome.trip {
        tracing::warn!("{trip}; recording kept up to that point");
    }
    let (_, json) = files.finish(&setup, outcome.trip, wall, None)?;
    if figures {
        report::render_run(out)
            .with_context(|| format!("{}: drawing the figures", out.display()))?;
    }
    println!("{json}");
    Ok(ExitCode::SUCCESS)
}
