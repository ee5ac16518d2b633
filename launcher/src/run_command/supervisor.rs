//! The supervised part of a run: the nodes started one after the other, each once the one
//! before reported ready, then watched until the plant finishes, a node dies or a signal comes.
//! A death is told to the plant at once (the supervision topic), so it replaces that node's
//! input by the safe state.

use super::RunOptions;
use super::processes::{self, Running};
use anyhow::{Result, bail};
use runtime::rt_sched::{self, Permission, plan};
use runtime::signals;
use scenario::Setup;
use std::path::Path;
use std::process::ExitStatus;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// How long the plant holds the safe state on the record after a node died, before the
/// launcher stops the run.
const SAFE_HOLD: Duration = Duration::from_millis(100);

/// How long a node may take to report ready.
const READY_WITHIN: Duration = Duration::from_secs(20);

/// How the supervision of a run ended.
pub(super) enum Supervised {
    /// The plant (or the bridge) finished and exited cleanly.
    Finished,
    /// SIGINT or SIGTERM reached the launcher.
    Interrupted,
    /// A node exited while the run was on.
    Died {
        name: &'static str,
        label: &'static str,
        status: String,
        wall_s: f64,
    },
}

/// A node's lines, as `(node, line)`.
pub(super) type Lines = (&'static str, String);

/// What the supervision of a run holds: the nodes, their log forwarders, their stdout lines,
/// the progress bar and the supervision topic.
pub(super) struct Watch {
    pub(super) nodes: Vec<Running>,
    pub(super) logs: Vec<std::thread::JoinHandle<()>>,
    pub(super) tx: mpsc::Sender<Lines>,
    pub(super) rx: mpsc::Receiver<Lines>,
    pub(super) bar: indicatif::ProgressBar,
    pub(super) supervision: runtime::supervision_port::SupervisionPort,
    pub(super) start: Instant,
}

/// The supervision bit of a node (what the plant replaces when it dies; 0 for the plant).
fn supervision_bit(name: &str) -> u32 {
    schedule::NodeId::from_name(name).map_or(0, schedule::NodeId::supervision_bit)
}

/// Starts the nodes, then watches them (module doc).
pub(super) fn supervise(
    o: &RunOptions,
    out: &Path,
    setup: &Setup,
    w: &mut Watch,
    perm: Option<&Permission>,
) -> Result<Supervised> {
    if let Some(early) = start_nodes(o, out, setup, w, perm)? {
        return Ok(early);
    }
    tracing::info!(node = "launcher", scenario = %setup.name(), mode = ?o.mode, "all nodes ready, running");
    // The supervision below is on the dead-node path (the plant's safe state waits for it):
    // under SCHED_FIFO, at the base controller's priority and on its CPUs, for as long as it
    // runs (threads started before keep their scheduling; the figures after are drawn on the
    // default scheduler).
    if let Some(p) = perm {
        rt_sched::apply("launcher", &plan("launcher", o.rt, o.placement, p));
    }
    watch(w)
}

/// Starts every node in order, each once the one before reported ready (the plant last);
/// `Some` when a signal came meanwhile.
fn start_nodes(
    o: &RunOptions,
    out: &Path,
    setup: &Setup,
    w: &mut Watch,
    perm: Option<&Permission>,
) -> Result<Option<Supervised>> {
    let remote = o.remote_base.as_ref();
    for (name, bin) in processes::node_list(o.plant, o.robot.is_some(), remote.is_some()) {
        let (running, stdout, stderr) = processes::spawn(name, bin, o, out, perm)?;
        w.nodes.push(running);
        processes::forward(name, stdout, w.tx.clone(), (w.bar.clone(), setup.t_m_s()));
        w.logs.push(processes::forward_stderr(stderr));
        // The gateway is ready once the remote node connected; the node that writes the
        // recording, with `--live-wait`, once a viewer came or the wait ran out.
        let within = match (bin, remote, o.live_wait) {
            ("gateway_node", Some(r), _) => READY_WITHIN + Duration::from_secs_f64(r.peer_wait_s),
            ("plant_node" | "bridge_node", _, Some(w)) => READY_WITHIN + Duration::from_secs_f64(w),
            _ => READY_WITHIN,
        };
        if let Some(early) = await_ready(name, w, within)? {
            return Ok(Some(early));
        }
        tracing::debug!(node = name, "ready");
    }
    Ok(None)
}

/// A node's start refused by what it talks to (the robot behind the bridge, the Zenoh link),
/// as the node said on its way out (`runtime::machine_line::start_refused`): `who` is the
/// run's `failure.node`.
#[derive(Debug)]
pub(super) struct StartRefused {
    pub(super) who: String,
    pub(super) node: &'static str,
    pub(super) reason: String,
}

impl std::fmt::Display for StartRefused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} refused the start of node {}: {}",
            match self.who.as_str() {
                "hardware" => "the robot (hardware)",
                "base_link" => "the Zenoh link (base_link)",
                w => w,
            },
            self.node,
            self.reason
        )
    }
}

impl std::error::Error for StartRefused {}

/// The node's `failed WHO REASON` line, if it sends one within a moment of its exit (its
/// stdout is read on another thread, so the line may come after the exit is seen).
fn refusal_of(node: &'static str, w: &Watch, seen: Option<StartRefused>) -> Option<StartRefused> {
    if seen.is_some() {
        return seen;
    }
    let until = Instant::now() + Duration::from_millis(300);
    while let Some(left) = until.checked_duration_since(Instant::now()) {
        match w.rx.recv_timeout(left) {
            Ok((n, line)) if n == node => {
                if let Some((who, reason)) = runtime::machine_line::parse_start_refused(&line) {
                    return Some(StartRefused {
                        who: who.to_string(),
                        node,
                        reason: reason.to_string(),
                    });
                }
            }
            Ok(_) => {}
            Err(_) => return None,
        }
    }
    None
}

/// Waits for node `name`'s ready report; an error if a node exits or it takes too long,
/// `Some` when a signal came meanwhile.
fn await_ready(name: &'static str, w: &mut Watch, within: Duration) -> Result<Option<Supervised>> {
    let t0 = Instant::now();
    let mut refused = None;
    loop {
        if signals::stopped() {
            tracing::warn!(node = "launcher", "interrupted while starting {name}");
            return Ok(Some(Supervised::Interrupted));
        }
        match w.rx.recv_timeout(Duration::from_millis(20)) {
            Ok((n, line)) if n == name && line.starts_with("ready") => return Ok(None),
            Ok((n, line)) if n == name => {
                if let Some((who, reason)) = runtime::machine_line::parse_start_refused(&line) {
                    refused = Some(StartRefused {
                        who: who.to_string(),
                        node: name,
                        reason: reason.to_string(),
                    });
                }
            }
            Ok(_) => {}
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(e) => bail!("{name}: {e}"),
        }
        let exited = w.nodes.iter_mut().find_map(|n| match n.child.try_wait() {
            Ok(Some(status)) => Some((n.label, status)),
            _ => None,
        });
        if let Some((label, status)) = exited {
            if let Some(r) = refusal_of(name, w, refused.take()) {
                // The node as the user knows it (`bridge`, not the plant's slot it takes).
                return Err(StartRefused { node: label, ..r }.into());
            }
            bail!("node {label} exited while starting ({status})");
        }
        if t0.elapsed() > within {
            bail!(
                "node {name} did not report ready within {} s",
                within.as_secs()
            );
        }
    }
}

/// Watches the running nodes until the plant finishes, one dies or a signal comes.
fn watch(w: &mut Watch) -> Result<Supervised> {
    loop {
        if signals::stopped() {
            tracing::warn!(node = "launcher", "interrupted: stopping the nodes");
            return Ok(Supervised::Interrupted);
        }
        for i in 0..w.nodes.len() {
            if let Ok(Some(status)) = w.nodes[i].child.try_wait() {
                return exited(&w.nodes[i], status, w);
            }
        }
        processes::wait_any(&w.nodes, Duration::from_millis(50));
    }
}

/// What node `n`'s exit with `status` means for the run. A death is told to the plant at
/// once, and the plant holds the safe state for a few periods on the record.
fn exited(n: &Running, status: ExitStatus, w: &Watch) -> Result<Supervised> {
    if n.name == "plant" && status.success() {
        return Ok(Supervised::Finished);
    }
    // A node that a terminal's Ctrl-C reached with the launcher stops with it.
    if signals::stopped() {
        return Ok(Supervised::Interrupted);
    }
    let seen_ns = transport::deadline::now_ns();
    let bit = supervision_bit(n.name);
    if bit != 0 {
        w.supervision.send(&messages::Supervision {
            dead: bit,
            stamp_ns: seen_ns,
        })?;
        std::thread::sleep(SAFE_HOLD);
    }
    Ok(Supervised::Died {
        name: n.name,
        label: n.label,
        status: status.to_string(),
        wall_s: w.start.elapsed().as_secs_f64(),
    })
}
