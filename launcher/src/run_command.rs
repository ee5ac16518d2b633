//! `launcher run`: the four node processes over iceoryx2, supervised.
//!
//! A run is: the checks before any process ([`prepare`]), the baseline loop beside the nodes
//! (`runtime::baseline`), the nodes started and watched ([`supervisor`], [`processes`]),
//! everything stopped and cleaned up ([`stop`]), then the summary completed ([`summary`]) and
//! the results shown ([`finish`], [`timing`]; the tables are `runtime::timing_table` and
//! `runtime::link_table`).

mod args;
mod processes;
pub mod remote_hosts;
mod summary;
mod supervisor;
mod timing;

use anyhow::{Context, Result};
pub use args::RunArgs;
use runtime::baseline::Baseline;
use runtime::node::Mode;
use runtime::rt_sched::{self, Permission, Placement, Policy};
use runtime::signals;
use scenario::{Overrides, Setup};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::mpsc;
use std::time::{Duration, Instant};
use supervisor::{Lines, Watch, supervise};

/// What takes the plant's place in `launcher run`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PlantSide {
    /// The simulated plant node.
    Sim,
    /// The hardware emulator behind the UDP bridge (the path a real robot takes).
    Bridge,
}

/// What `launcher run` was asked to do.
pub struct RunOptions<'a> {
    pub scenario: &'a Path,
    pub mode: Mode,
    /// `None`: a fresh folder under `out/`.
    pub out: Option<&'a Path>,
    pub force: bool,
    pub prefix: &'a str,
    pub figures: bool,
    pub overrides: Overrides,
    pub trigger: runtime::node::Trigger,
    pub plant: PlantSide,
    pub link_delay_ms: Option<f64>,
    /// Lock-step: the CPU every node runs on.
    pub cpu: Option<usize>,
    /// Real time: how the loops are scheduled, and where they run.
    pub rt: Policy,
    pub placement: Placement,
    /// `--plant bridge` with an external robot at this address instead of the emulator.
    pub robot: Option<std::net::SocketAddr>,
    /// Lock-step: simulated time paced to wall time by this factor.
    pub pace: Option<f64>,
    /// `--live`: the plant serves the run to Foxglove on this address.
    pub live: Option<std::net::SocketAddr>,
    /// `--live-wait` (s): the plant (or bridge) waits for a viewer before its first period.
    pub live_wait: Option<f64>,
    /// The base controller on another host (`--host`), if placed there.
    pub remote_base: Option<remote_hosts::RemoteBase<'a>>,
}

/// `sim::Verdict` of a summary's `verdict` string.
fn verdict_of(summary: &Value) -> sim::Verdict {
    match summary["verdict"].as_str() {
        Some("converged") => sim::Verdict::Converged,
        Some("bounded") => sim::Verdict::Bounded,
        Some("growing") => sim::Verdict::Growing,
        Some("too_short") => sim::Verdict::TooShort,
        Some("diverged") => sim::Verdict::Diverged,
        Some("interrupted") => sim::Verdict::Interrupted,
        _ => sim::Verdict::Failed,
    }
}

/// Real time with scheduling on: what the system permits, found once; one warning naming what
/// is missing and how to grant it, then the run goes on with what is permitted.
fn probe_realtime(o: &RunOptions) -> Option<Permission> {
    if o.mode != Mode::Realtime || o.rt == Policy::Off {
        return None;
    }
    let perm = rt_sched::probe();
    if !perm.missing.is_empty() {
        tracing::warn!(
            node = "launcher",
            "real-time scheduling not fully permitted here, running without what is missing \
             (--no-rt silences this): {}",
            perm.missing.join("; ")
        );
    }
    Some(perm)
}

/// Before any shared memory or process: the scenario loaded, the output folder made (a run
/// that cannot write its recording, or would mix its files with an earlier run's, is
/// refused), the resources of dead runs on the prefix removed and a live run on it refused,
/// the signal handler installed. With what removes the run's resources once it is over.
fn prepare(o: &RunOptions) -> Result<(Setup, PathBuf, impl FnOnce() + use<>)> {
    let setup = Setup::load_with_overrides(o.scenario, &o.overrides)?;
    for w in &setup.model().nonphysical_inertia {
        tracing::warn!(
            "{}: {w}; loaded as `accept_nonphysical_inertia` asks",
            o.scenario.display()
        );
    }
    let prefix = o.prefix;
    // Before the output folder is made: a refused prefix leaves no empty folder behind.
    let config = transport::run_config(prefix).map_err(|e| {
        runtime::usage::UsageError(format!(
            "--prefix {prefix:?}: not usable as an iceoryx2 file-name prefix ({}); use letters, \
             digits, `_` and `-`",
            e.detail
        ))
    })?;
    let out =
        runtime::out_dir::prepare(o.out, setup.name(), o.force, &runtime::out_dir::RUN_FILES)?;
    let removed = transport::cleanup_stale(&config)?;
    if removed > 0 {
        tracing::warn!(
            node = "launcher",
            removed,
            "removed the resources of nodes of an earlier run that died"
        );
    }
    let alive = transport::alive_nodes(&config)?;
    if alive > 0 {
        return Err(runtime::usage::UsageError(format!(
            "--prefix {prefix}: another run is active on this iceoryx2 prefix ({alive} live nodes); stop it or pass another --prefix"
        ))
        .into());
    }
    if transport::remove_run_files(&config, prefix) > 0 {
        tracing::debug!(node = "launcher", "removed files left by an earlier run");
    }
    signals::install().context("installing the SIGINT/SIGTERM handler")?;
    tracing::info!(node = "launcher", out = %out.display(), "writing the run");
    let prefix = prefix.to_string();
    let remove_resources = move || {
        let _ = transport::cleanup_stale(&config);
        transport::remove_run_files(&config, &prefix);
    };
    Ok((setup, out, remove_resources))
}

/// Every node stopped (the plant first; it stops itself on an interrupt and finishes the
/// recording, so it gets a moment), their last log lines copied, the progress bar cleared and
/// the run's shared memory removed. The nodes and their remaining stdout lines are returned.
fn stop(
    w: Watch,
    remove_resources: impl FnOnce(),
) -> (Vec<processes::Running>, mpsc::Receiver<Lines>) {
    let Watch {
        mut nodes,
        logs,
        rx,
        bar,
        supervision,
        ..
    } = w;
    processes::stop_all(&mut nodes, Duration::from_millis(900));
    // Every node has exited: their last log lines are in the pipes.
    for h in logs {
        let _ = h.join();
    }
    runtime::progress::clear(&bar);
    drop(supervision);
    remove_resources();
    (nodes, rx)
}

/// The summary written, the timing table and the figures drawn, the summary printed on
/// stdout and the verdict said on stderr.
fn finish(
    o: &RunOptions,
    setup: &Setup,
    out: &Path,
    summary: &Value,
    timing: &serde_json::Map<String, Value>,
    plant_wrote: bool,
) -> Result<()> {
    let summary_path = out.join("summary.json");
    let json = serde_json::to_string_pretty(summary)?;
    sim::summary_room::give_back(out);
    std::fs::write(&summary_path, &json)
        .with_context(|| format!("{}: cannot write", summary_path.display()))?;
    for line in runtime::timing_table::table(timing)
        .into_iter()
        .chain(runtime::link_table::rows(timing))
    {
        runtime::progress::eprint_line(&line);
    }
    if o.figures && summary["ticks"].as_u64().is_some_and(|t| t > 0) && plant_wrote {
        let title = sim::figure_title(summary);
        report::render_run_titled(out, &title)
            .with_context(|| format!("{}: drawing the figures", out.display()))?;
        report::render_tracking_titled(out, &title)
            .with_context(|| format!("{}: drawing the tracking figure", out.display()))?;
    }
    crate::summary_text::print(summary, &json, &summary_path);
    let text = sim::verdict_text(summary);
    runtime::progress::eprint_line(&format!(
        "launcher: {}: {text}; files in {}",
        setup.name(),
        out.display()
    ));
    Ok(())
}

pub fn run(o: &RunOptions) -> Result<ExitCode> {
    let (setup, out, remove_resources) = prepare(o)?;
    let out = out.as_path();
    let perm = probe_realtime(o);
    let baseline = Baseline::start(o.mode, setup.t_m_s(), (o.rt, o.placement), perm.as_ref());
    let (tx, rx) = mpsc::channel();
    let supervision = runtime::supervision_port::SupervisionPort::open(o.prefix)?;
    let mut w = Watch {
        nodes: Vec::new(),
        logs: Vec::new(),
        tx,
        rx,
        bar: runtime::progress::run_bar(setup.ticks(), setup.t_m_s()),
        supervision,
        start: Instant::now(),
    };
    // The supervision runs at SCHED_FIFO on its CPUs; the closing work does not.
    let cpus = rt_sched::allowed_cpus();
    let result = supervise(o, out, &setup, &mut w, perm.as_ref());
    rt_sched::reset_to(&cpus);
    let (nodes, rx) = stop(w, remove_resources);
    let baseline = baseline.and_then(Baseline::stop);
    let timing = timing::collect(&rx, &nodes, baseline);

    let summary_path = out.join("summary.json");
    let (mut summary, plant_wrote) = summary::read_or_stand_in(&summary_path, &setup);
    let supervised = match result {
        Ok(s) => s,
        Err(e) => {
            // A node that could not start: on the record, then the error.
            summary::record_start_failure(&mut summary, &summary_path, &e);
            return Err(e);
        }
    };
    let signal = signals::received();
    summary::record_outcome(
        &mut summary,
        &supervised,
        plant_wrote,
        signal,
        &setup,
        &nodes,
    );
    if !plant_wrote {
        summary::mark_unfinished(&mut summary, out);
    }
    summary::complete(&mut summary, o, &timing, perm.as_ref());
    // For the figures (fig_pc.png says "PC off") and the reader.
    summary["pc_enabled"] = Value::Bool(setup.file().passivity.enabled);
    runtime::link_summary::record(&mut summary, &timing);
    finish(o, &setup, out, &summary, &timing, plant_wrote)?;
    Ok(ExitCode::from(sim::exit_status(
        verdict_of(&summary),
        signal,
    )))
}
