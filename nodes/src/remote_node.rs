//! `launcher node base_ctrl SCENARIO --connect tcp/ADDR:PORT`: the base controller on its own
//! computer, the usual ports and runner over the Zenoh link instead of the shared memory. It
//! waits for the plant's host, runs until the host says the run ended, and prints its timing
//! and what it received over the link, which it also sends to the host for its summary.

use anyhow::Result;
use runtime::node::{Mode, NodeArgs, NodeShell, Trigger};
use schedule::NodeId;
use std::path::PathBuf;
use std::sync::atomic::Ordering::Relaxed;
use std::time::Duration;
use zenoh_bus::{LinkConfig, Side, ZenohBus};

#[derive(clap::Args, Debug)]
pub struct RemoteNodeArgs {
    /// The node to run here; only `base_ctrl` can be placed on another host.
    pub node: String,
    /// The scenario file (the same as the plant's host runs).
    pub scenario: PathBuf,
    #[arg(long, value_enum, default_value = "lockstep")]
    pub mode: Mode,
    /// The plant's host (`tcp/ADDR:PORT`, what it listens on: `run --host base_ctrl=...`).
    #[arg(long, required = true)]
    pub connect: Vec<String>,
    /// The link's credentials file (`user:password` lines; this end is the first line).
    #[arg(long)]
    pub auth: Option<PathBuf>,
    /// Channel impairments on top of the scenario's, as given to `launcher run`.
    #[arg(long)]
    pub impair: Vec<String>,
    /// Simulated time (s) in place of the scenario's `duration_s`, as given to `launcher run`.
    #[arg(long)]
    pub duration: Option<f64>,
}

/// The shell of a node started from the launcher's own command line (logging and signals are
/// the launcher's already).
fn shell_of(a: &RemoteNodeArgs) -> Result<NodeShell> {
    let args = NodeArgs {
        scenario: a.scenario.clone(),
        mode: a.mode,
        prefix: String::new(),
        out: PathBuf::from("."),
        impair: a.impair.clone(),
        trigger: Trigger::Deadline,
        cpu: None,
        duration: a.duration,
        // Pacing is the plant's, on the first host.
        pace: None,
        live: None,
        live_wait: None,
    };
    let overrides = scenario::Overrides {
        impair: a.impair.clone(),
        duration_s: a.duration,
    };
    runtime::signals::install()?;
    Ok(NodeShell {
        setup: scenario::Setup::load_with_overrides(&a.scenario, &overrides)?,
        args,
        stop: Default::default(),
        signals: true,
    })
}

/// Refused handshakes (Zenoh retries every 0.5 s) after which the node gives up.
const REFUSALS_TO_GIVE_UP: u64 = 3;

/// Runs the remote node (module doc).
pub fn remote_node(a: &RemoteNodeArgs) -> Result<()> {
    if a.node != NodeId::Base.name() {
        return Err(runtime::usage::UsageError(format!(
            "launcher node {}: only base_ctrl can run on another host",
            a.node
        ))
        .into());
    }
    for ep in &a.connect {
        zenoh_bus::check_endpoint("--connect", ep)
            .map_err(|e| runtime::usage::UsageError(e.to_string()))?;
        if a.auth.is_none() && !runtime::endpoint::is_loopback(ep) {
            return Err(runtime::usage::UsageError(format!(
                "--connect {ep}: a link off the loopback needs --auth FILE (README, \"Several hosts\")"
            ))
            .into());
        }
    }
    let shell = shell_of(a)?;
    let cfg = LinkConfig {
        side: Side::Remote,
        listen: vec![],
        connect: a.connect.clone(),
        auth: a
            .auth
            .as_deref()
            .map(crate::gateway::credentials)
            .transpose()?,
        lossless: a.mode == Mode::Lockstep,
    };
    crate::handshake_refusals::watch();
    let link = ZenohBus::open(&cfg)?;
    tracing::info!(node = "base_ctrl", endpoint = ?a.connect, "connecting to the plant's host");
    while !link.wait_peer(Duration::from_millis(200))? {
        if shell.stopped() {
            return Ok(());
        }
        // Credentials do not fix themselves: after a few refusals in a row, say so and stop.
        if crate::handshake_refusals::closed_by_peer() >= REFUSALS_TO_GIVE_UP {
            let ep = a.connect.join(", ");
            return Err(match (&cfg.auth, &a.auth) {
                (Some(c), Some(file)) => anyhow::anyhow!(
                    "{ep}: the plant's host refused this node's credentials \
                     {REFUSALS_TO_GIVE_UP} times (user `{}` of --auth {}): its --link-auth file \
                     has another password for that user, or not the user (Zenoh's \
                     user/password check; both ends need the same `user:password` line)",
                    c.user,
                    file.display()
                ),
                _ => anyhow::anyhow!(
                    "{ep}: the plant's host closed the link {REFUSALS_TO_GIVE_UP} times \
                     during the handshake: it asks for credentials (--link-auth) and this \
                     node has none (--auth FILE, README \"Several hosts\")"
                ),
            });
        }
    }
    let ports = crate::base_ports::BasePorts::<ZenohBus>::open(&shell, &link)?;
    link.ready()?;
    tracing::info!(node = "base_ctrl", "connected; running");
    // The host's goodbye ends the run here too; a lost link does not (it may come back).
    let watch = {
        let (link, stop) = (link.clone(), shell.stop.clone());
        std::thread::spawn(move || {
            let mut seen = 0;
            while !stop.load(Relaxed) {
                if link.bye_received() {
                    stop.store(true, Relaxed);
                }
                seen = link
                    .wait_activity(seen, Duration::from_millis(100))
                    .unwrap_or(seen);
            }
        })
    };
    let report = runtime::controller_main::run_controller(&shell, &link, ports);
    shell.stop.store(true, Relaxed);
    let _ = watch.join();
    let mut report = report?;
    if let Some(o) = report.as_object_mut() {
        o.insert("link".into(), serde_json::to_value(link.report())?);
    }
    // The host puts it in its summary beside its own account of the link.
    if let Err(e) = link.send_report(report.to_string().as_bytes()) {
        tracing::warn!(
            node = "base_ctrl",
            "sending the closing report to the host: {e}"
        );
    }
    runtime::machine_line::emit(format_args!("timing {report}"));
    link.close();
    Ok(())
}
