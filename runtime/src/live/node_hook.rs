//! `--live` in the node that writes a `launcher run`'s recording (the plant node, or the bridge
//! node with `--plant bridge`): the recording's channels live in that process (the MCAP
//! writer's context), so the server joins them there rather than having every period copied
//! to another process. Its threads and the writer's are started before the node's loop takes
//! its real-time plan, on the default scheduler and the CPUs the 1 kHz loops do not use
//! ([`crate::background_threads`]); the loop only hands batches of periods to the writer, which
//! only queues for the server, so a stalled viewer cannot reach the loop.

use crate::live::view::LiveView;
use crate::node::{Mode, NodeShell};
use anyhow::{Context, Result};
use sim::RunFiles;

/// The CPUs beside the 1 kHz loops': real time, all but the node's plan (`--placement
/// fast-last`); lock-step, all but the nodes' `--cpu`. None where the loops are not placed.
fn background_cpus(shell: &NodeShell) -> Option<Vec<usize>> {
    let fast: Vec<usize> = match shell.args.mode {
        Mode::Realtime => crate::rt_sched::plan_from_env().cpus.unwrap_or_default(),
        Mode::Lockstep => shell.args.cpu.into_iter().collect(),
    };
    crate::background_threads::cpus_beside(&fast)
}

/// The run's files, with the MCAP channels streamed when `--live` asks, and the server on
/// them; its address on stdout (`live ADDR`, which the launcher shows). Call before the
/// node's loop takes its plan: the threads started here inherit this thread's placement.
pub fn create_files(shell: &NodeShell) -> Result<(RunFiles, Option<LiveView>)> {
    let beside = background_cpus(shell);
    crate::background_threads::place_calling_thread(beside.as_deref());
    let files =
        RunFiles::create_streaming(&shell.args.out, &shell.setup, shell.args.live.is_some())?;
    let (Some(addr), Some(context)) = (shell.args.live, files.stream_context()) else {
        return Ok((files, None));
    };
    let urdf = crate::live::view::urdf_of(&shell.setup);
    let mut live = LiveView::start(&context, addr, urdf, beside)?;
    println!("live {}", live.addr());
    // `--live-wait`: before the loop's first period (and before this node reports ready,
    // so the launcher's readiness limit for it includes the wait).
    if let Some(limit) = shell.args.live_wait {
        live.wait_for_viewer(limit);
    }
    Ok((files, Some(live)))
}

/// At the end, before the files are finished: the live view's threads noted, the MCAP file
/// and stream ended (every period passed on), the server stopped; its `live` entry.
pub fn finish_live(
    shell: &NodeShell,
    files: &mut RunFiles,
    live: Option<LiveView>,
) -> Result<serde_json::Value> {
    let Some(mut l) = live else {
        return Ok(crate::live::view::not_live());
    };
    l.note_threads(files);
    files
        .finish_mcap()
        .with_context(|| format!("{}: the MCAP recording", shell.args.out.display()))?;
    Ok(l.stop())
}
