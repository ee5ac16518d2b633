//! `launcher sim`: one scenario in one process, recorded.

use anyhow::{Context, Result};
use scenario::Setup;
use sim::RunFiles;
use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Runs the scenario, writes `recording.csv`, `summary.json` and the figures into `out`, and
/// prints the summary. Exit status 0 whatever the verdict: a diverging scenario that diverges is
/// a successful run.
pub fn sim(scenario: &Path, out: &Path, figures: bool, impair: &[String]) -> Result<ExitCode> {
    let setup = Setup::load_with(scenario, impair)?;
    for w in &setup.model.nonphysical_inertia {
        tracing::warn!(
            "{}: {w}; loaded as `accept_nonphysical_inertia` asks",
            scenario.display()
        );
    }
    let mut files = RunFiles::create(out, &setup).with_context(|| {
        format!(
            "--out {}: cannot create the output folder or write in it",
            out.display()
        )
    })?;
    let span = tracing::info_span!("sim", node = "launcher", scenario = %setup.file.name);
    let _guard = span.enter();
    tracing::info!(ticks = setup.ticks, ratio = setup.ratio, "running");
    // Ctrl-C ends the run at the next period with its files finished (CSV flushed, MCAP
    // indexed, summary of the periods run), as `launcher run` does.
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .context("installing the SIGINT/SIGTERM handler")?;
    let start = Instant::now();
    let outcome = sim::run(&setup, |tick| {
        if stop.load(Ordering::Relaxed) {
            return Err(std::io::Error::from(std::io::ErrorKind::Interrupted));
        }
        files.add(tick)
    });
    let (trip, inputs) = match outcome {
        Ok(o) => (
            o.trip,
            Some(sim::inputs_report(&o.safe_events, &o.channels)),
        ),
        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {
            tracing::warn!("interrupted: recording kept up to that point");
            (None, None)
        }
        Err(e) => return Err(e.into()),
    };
    let wall = start.elapsed().as_secs_f64();
    if let Some(trip) = &trip {
        tracing::warn!("{trip}; recording kept up to that point");
    }
    let (_, json) = files.finish(&setup, trip, wall, inputs.map(|v| ("inputs", v)))?;
    if figures {
        report::render_run(out)
            .with_context(|| format!("{}: drawing the figures", out.display()))?;
    }
    println!("{json}");
    Ok(ExitCode::SUCCESS)
}
