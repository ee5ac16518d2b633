//! The gateway: on the plant's host, it stands in for a node placed on another computer (the
//! base controller) and carries that node's traffic between the run's iceoryx2 bus and the
//! Zenoh link, as dora-rs's daemons do between hosts. To the local nodes it is the base
//! controller: it reads the base's inputs (state, arm and observer commands, at the base's
//! queue depths) and its wake-up event, and publishes the base's command and wake-ups.
//!
//! Two threads, one per direction, each with its own iceoryx2 node. Each takes the pending
//! wake-ups first and the messages after, then forwards the messages before the wake-ups: a
//! wake-up is never forwarded ahead of the messages it follows (lock-step depends on it).
//! Neither is a control loop: the base runs at 2 Hz, and nothing here runs in a 1 kHz loop.
//!
//! A lost peer ends the gateway with an error naming it, unless `--on-link-loss resume`: then
//! it waits for the peer to come back (the plant's watchdog holds the base's input in its
//! safe state meanwhile) and goes on.

use anyhow::{Context, Result, bail};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use runtime::node::{Mode, NodeArgs, NodeShell, POLL};
use scenario::Channel;
use schedule::NodeId;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use transport::{Bus, Drain, Notify, Publish, Transport};
use zenoh_bus::{LinkReport, ZenohBus};

/// What the gateway does when the link is lost during a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum OnLinkLoss {
    /// End the gateway: the launcher names the base controller lost and stops the run.
    Stop,
    /// Wait for the peer to reconnect and go on; the plant holds the safe state meanwhile.
    Resume,
}

#[derive(clap::Parser, Debug)]
pub struct GatewayArgs {
    #[command(flatten)]
    pub node: NodeArgs,
    /// The endpoint this host listens on for the remote node (`tcp/ADDR:PORT`).
    #[arg(long)]
    pub listen: String,
    /// The link's credentials file (`user:password` lines; this end is the first line).
    #[arg(long)]
    pub auth: Option<PathBuf>,
    /// How long to wait for the remote node to connect and open its ports (s).
    #[arg(long, default_value_t = 60.0)]
    pub peer_wait: f64,
    #[arg(long, value_enum, default_value = "stop")]
    pub on_link_loss: OnLinkLoss,
}

/// The first `user:password` line of a credentials file: this end's own, and the file is the
/// dictionary of those it accepts.
pub fn credentials(file: &std::path::Path) -> Result<zenoh_bus::Credentials> {
    let text = std::fs::read_to_string(file)
        .with_context(|| format!("{}: cannot read the credentials file", file.display()))?;
    let line = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .with_context(|| format!("{}: no `user:password` line", file.display()))?;
    let Some((user, password)) = line.split_once(':') else {
        bail!("{}: expected `user:password` lines", file.display());
    };
    if user.is_empty() || password.is_empty() {
        bail!("{}: an empty user or password", file.display());
    }
    Ok(zenoh_bus::Credentials {
        user: user.into(),
        password: password.into(),
        dictionary: file.to_path_buf(),
    })
}

/// How the link ended for the gateway's report: the peer's losses and the outcome.
#[derive(Default)]
struct LinkEvents {
    losses: Vec<f64>,
    resumed: u64,
    /// The run stopped for a lost link, at this time (s after the gateway was ready).
    stopped_at: Option<f64>,
}

/// Waits up to `peer_wait` s for the remote node; says once, when it happens, that a peer was
/// refused for its credentials (Zenoh keeps that to a DEBUG line and the peer retries).
fn wait_for_remote(
    link: &ZenohBus,
    listen: &str,
    auth: Option<&std::path::Path>,
    peer_wait: f64,
) -> Result<bool> {
    let deadline = std::time::Instant::now() + Duration::from_secs_f64(peer_wait.max(0.0));
    let mut warned = false;
    loop {
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        if link.wait_peer_ready(left.min(Duration::from_millis(250)))? {
            return Ok(true);
        }
        if !warned && crate::handshake_refusals::refused_here() > 0 {
            warned = true;
            tracing::warn!(
                endpoint = %listen,
                "a node tried to join with credentials that {} does not accept (another \
                 password for its user, an unknown user, or none); waiting for one that has them",
                auth.map_or("--link-auth".into(), |f| f.display().to_string())
            );
        }
        if left.is_zero() {
            return Ok(false);
        }
    }
}

/// The gateway's `main` (module doc).
pub fn gateway_main(args: GatewayArgs) -> Result<()> {
    let GatewayArgs {
        node,
        listen,
        auth,
        peer_wait,
        on_link_loss,
    } = args;
    let shell = NodeShell::start_with(NodeId::Base.name(), node)?;
    let span = tracing::info_span!("node", node = "gateway");
    let _g = span.enter();
    let cfg = zenoh_bus::LinkConfig {
        side: zenoh_bus::Side::Host,
        listen: vec![listen.clone()],
        connect: vec![],
        auth: auth.as_deref().map(credentials).transpose()?,
        lossless: shell.args.mode == Mode::Lockstep,
    };
    // A link that does not come up is the link's failure (`failure.node = "base_link"`, as
    // for a link lost later), said to the launcher before this node exits.
    let refused = |e: anyhow::Error| {
        runtime::machine_line::start_refused(LINK, &e);
        e
    };
    crate::handshake_refusals::watch();
    let link = ZenohBus::open(&cfg)
        .map_err(anyhow::Error::from)
        .map_err(refused)?;
    tracing::info!(endpoint = %listen, "waiting for the remote base_ctrl");
    if !wait_for_remote(&link, &listen, auth.as_deref(), peer_wait).map_err(refused)? {
        let refusals = crate::handshake_refusals::refused_here();
        let why = if refusals > 0 {
            format!(
                "; {refusals} attempts to join were refused for their credentials (a user or \
                 password that {} does not list, or none)",
                auth.as_deref()
                    .map_or("--link-auth".into(), |f| f.display().to_string())
            )
        } else {
            String::new()
        };
        return Err(refused(anyhow::anyhow!(
            "base_ctrl: no remote node connected at {listen} within {peer_wait} s{why}"
        )));
    }
    tracing::info!(endpoint = %listen, "remote base_ctrl connected");
    let down = {
        let (link, prefix) = (link.clone(), shell.args.prefix.clone());
        let stop = shell.stop.clone();
        let schedule = shell.setup.schedule();
        std::thread::spawn(move || downlink(&link, &prefix, &stop, &schedule))
    };
    let up = uplink(&shell, &link, on_link_loss);
    shell.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = link.bye();
    // The remote's own timing and account of the link, if it answers in time (the launcher
    // allows a stopping node 0.9 s).
    let remote = link
        .wait_report(Duration::from_millis(500))
        .ok()
        .flatten()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok());
    let down = down
        .join()
        .map_err(|_| anyhow::anyhow!("gateway: the downlink thread panicked"))?;
    let events = up?;
    down?;
    let report = link.report();
    let mut line = timing_line(&report, &events, on_link_loss);
    line["remote_node"] = remote.unwrap_or(serde_json::Value::Null);
    runtime::machine_line::emit(format_args!("timing {line}"));
    link.close();
    if let Some(t) = events.stopped_at {
        bail!("base_ctrl: the link to the remote node was lost {t:.1} s into the run");
    }
    Ok(())
}

/// The link's name in the run's record (the launcher's `failure.node` when it fails).
const LINK: &str = "base_link";

/// The gateway's `timing` line: the link as received here, the losses and the outcome.
fn timing_line(r: &LinkReport, e: &LinkEvents, outcome: OnLinkLoss) -> serde_json::Value {
    serde_json::json!({
        "cycles": r.received,
        "link": r,
        "link_losses_s": e.losses,
        "link_resumed": e.resumed,
        "link_stopped_run": e.stopped_at.is_some(),
        "on_link_loss": outcome,
    })
}

/// iceoryx2 to Zenoh: the base's inputs and its wake-up; watches the peer.
fn uplink(shell: &NodeShell, link: &ZenohBus, outcome: OnLinkLoss) -> Result<LinkEvents> {
    let bus = Bus::open("base_ctrl_gw_up", &shell.args.prefix)?;
    let n = u64::from(shell.setup.ratio());
    let state = shell.subscriber::<PlantState, _>(&bus, Channel::StateToBase, n)?;
    let arm = shell.subscriber::<ArmCommand, _>(&bus, Channel::ArmToBase, n)?;
    let pc = shell.subscriber::<PcCommand, _>(&bus, Channel::PcToBase, n)?;
    let wake = bus.listener(NodeId::Base)?;
    let (state_out, arm_out, pc_out) = (link.publisher()?, link.publisher()?, link.publisher()?);
    let to_base = link.notifier(NodeId::Base)?;
    // Real time has no wake-ups for the base: forward what came every millisecond.
    let every = match shell.args.mode {
        Mode::Lockstep => POLL,
        Mode::Realtime => Duration::from_millis(1),
    };
    let start = Instant::now();
    let mut events = LinkEvents::default();
    let mut seen_losses = link.peer_losses();
    shell.ready(NodeId::Base.name());
    while !shell.stopped() {
        let ids = wake.wait_ids(every)?;
        state.drain(|s| forward(&state_out, &s))?;
        arm.drain(|a| forward(&arm_out, &a))?;
        pc.drain(|p| forward(&pc_out, &p))?;
        for id in (0..64).filter(|b| ids & (1 << b) != 0) {
            to_base.notify_id(id)?;
        }
        // In lock-step a send blocks while Zenoh waits out a silent link: the loss and the
        // return may both have happened meanwhile, so the count decides, not the present state.
        let losses = link.peer_losses();
        if losses > seen_losses || !link.peer_alive() {
            let t = start.elapsed().as_secs_f64();
            events.losses.push(t);
            tracing::warn!(
                node = "gateway",
                at_s = t,
                "link to the remote base_ctrl lost"
            );
            if outcome == OnLinkLoss::Stop {
                events.stopped_at = Some(t);
                break;
            }
            while !link.peer_alive() && !shell.stopped() {
                link.wait_peer(POLL)?;
            }
            if link.peer_alive() {
                events.resumed += 1;
                tracing::info!(
                    node = "gateway",
                    "link to the remote base_ctrl back; resuming"
                );
            }
            seen_losses = link.peer_losses();
        }
    }
    Ok(events)
}

/// One message onto the link; a failed send is logged (the peer may be gone), not fatal here:
/// the peer watch decides.
fn forward<T: transport::Topic>(p: &impl Publish<T>, v: &T) {
    if let Err(e) = p.send(v) {
        tracing::debug!(node = "gateway", "forwarding {}: {e}", T::NAME);
    }
}

/// Zenoh to iceoryx2: the base's command and the wake-ups it hands over.
fn downlink(
    link: &ZenohBus,
    prefix: &str,
    stop: &std::sync::atomic::AtomicBool,
    schedule: &schedule::Schedule,
) -> Result<()> {
    let bus = Bus::open("base_ctrl_gw_down", prefix)?;
    let cmd_in = link.subscriber_buffered::<BaseCommand>(transport::MAX_BUFFER)?;
    let cmd_out = bus.publisher::<BaseCommand>()?;
    let mut to: Vec<Option<transport::Notifier>> = Vec::new();
    for target in NodeId::ALL {
        to.push(if schedule.may_wake(NodeId::Base, target) {
            Some(bus.notifier(target)?)
        } else {
            None
        });
    }
    let mut seen = 0;
    while !stop.load(std::sync::atomic::Ordering::Relaxed) && !runtime::signals::stopped() {
        seen = link.wait_activity(seen, POLL)?;
        let events = link.take_events()?;
        cmd_in.drain(|c| {
            if let Err(e) = cmd_out.send(&c) {
                tracing::warn!(node = "gateway", "publishing the base command: {e}");
            }
        })?;
        for (target, ids) in NodeId::ALL.into_iter().zip(events) {
            let Some(n) = &to[target as usize] else {
                continue;
            };
            for id in (0..64).filter(|b| ids & (1 << b) != 0) {
                n.notify_id(id)?;
            }
        }
    }
    Ok(())
}
