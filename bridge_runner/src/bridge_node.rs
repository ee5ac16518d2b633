//! The bridge node (its binary is `launcher/src/bin/bridge_node.rs`): takes the plant's place on the
//! bus and talks to the robot over UDP.
//!
//! Real time, on the bus's `T_m` grid whatever the robot's own clock does: at the start of each
//! period (where the plant node publishes) it publishes as `plant/state` the newest state from
//! the robot, rolled forward with the robot model over the commands sent but not yet acting
//! ([`bridge::Predictor`], `[bridge] prediction = "model"`, the default): the state from which
//! this period's command will act. So neither a delay on the link nor the robot's clock phase
//! or drift enters the controllers' loops (the roll-out absorbs whatever lies between the
//! robot's cycle and the bus's). With `"off"` it publishes each new measurement as it is, at the
//! same point. At the send point of each period (45 % of `T_m`, re-sent at 65 % and 80 % if
//! something new came; moved to 80 % while the robot's cycle sits on it, see
//! [`bridge::RobotPhase`]) it sends the latest commands, within the URDF's joint limits
//! ([`bridge::Limits`]). Nothing that fails the link's checks reaches the bus.
//!
//! Before the run it takes the robot's first state and checks it against the scenario's
//! `[initial]` ([`bridge::start_differences`]); at every end it lives through (last period,
//! divergence guard, SIGINT/SIGTERM, a controller's death, its own failure) it sends the robot
//! a stop packet and waits for the robot to acknowledge it. It records the run (the files of
//! `launcher sim`) from what it measured.
//!
//! In lock-step mode it runs the plant node's lock-step schedule instead, and the hardware (the
//! emulator) steps once per command: the recording is then `launcher sim`'s, byte for byte.

use anyhow::{Context, Result, bail};
use bridge::{CommandMsg, Kind, Payload, StopReason, wire};
use messages::PlantState;
use runtime::node::{Mode, NodeArgs, NodeShell};
use runtime::plant_inputs::{PlantInputs, Taken};
use std::net::SocketAddr;
use std::time::{Duration, Instant};
use transport::{Bus, LoopStats, Transport, deadline};

pub use crate::recording::Recording;

/// The bridge's command line: the node's, and where the robot is.
#[derive(clap::Parser, Debug)]
pub struct BridgeArgs {
    #[command(flatten)]
    pub node: NodeArgs,
    /// The robot: the address it receives commands on and sends its states from (overrides the
    /// scenario's `[bridge] hardware_addr`).
    #[arg(long, value_name = "ADDR:PORT")]
    pub robot: Option<SocketAddr>,
}

/// A lock-step period that takes longer than this means a peer is gone.
pub(crate) const PEER_TIMEOUT: Duration = Duration::from_secs(5);

/// Predictions in a row that may fail for a round trip longer than the predictor rolls
/// before the run stops (a tenth of a second of states at 1 kHz).
pub(crate) const TOO_LONG_LIMIT: u32 = 100;

/// Publish points a measurement may serve (rolled one period further each time) when no newer
/// one came: a robot whose clock runs slow, or a state that came a hair after the point.
/// Older than that, the robot counts as silent for the bus (nothing is published).
pub(crate) const MAX_REUSE: u32 = 2;

/// The stop packet is sent up to this many times, [`STOP_RESEND`] apart, until a state with
/// the stopped bit acknowledges it.
pub(crate) const STOP_TRIES: u32 = 20;
pub(crate) const STOP_RESEND: Duration = Duration::from_millis(5);

/// The send points (percent of `T_m`): the usual ones, and the ones used while the robot's
/// cycle sits on the first usual one.
pub(crate) const SEND_EARLY: [u64; 3] = bridge::SEND_PHASES;
pub(crate) const SEND_LATE: [u64; 3] = [80, 88, 95];

/// How a run through the bridge ended.
pub(crate) enum Ending {
    /// Its last period.
    Finished,
    /// The divergence guard tripped.
    Guard,
    /// SIGINT or SIGTERM.
    Interrupted,
    /// The bridge's own error.
    Failed(anyhow::Error),
}

/// Everything the bridge's loops share.
pub(crate) struct Bridge<'a, B: Transport = Bus> {
    pub(crate) shell: &'a NodeShell,
    pub(crate) setup: &'a scenario::Setup,
    pub(crate) cfg: bridge::BridgeConfig,
    pub(crate) bus: B,
    pub(crate) state_out: B::Publisher<PlantState>,
    pub(crate) inputs: PlantInputs<B>,
    pub(crate) link: bridge::Link,
    pub(crate) rec: Recording<'a>,
    pub(crate) stats: LoopStats,
    pub(crate) limits: bridge::Limits,
    pub(crate) phase: bridge::RobotPhase,
    pub(crate) pc_every_period: bool,
    /// The newest state received and its tick (for the stop packet).
    pub(crate) last_tick: u64,
    pub(crate) prediction: Option<bridge::PredictionStats>,
    pub(crate) skipped_periods: u64,
}

/// The stop as it went: what was sent and whether the robot acknowledged it.
#[derive(serde::Serialize)]
pub(crate) struct StopReport {
    pub(crate) reason: StopReason,
    pub(crate) packets_sent: u32,
    pub(crate) acknowledged: bool,
    /// From the first stop packet to the acknowledging state (ms); `null` without one.
    pub(crate) ack_ms: Option<f64>,
    /// `last_tick` of the last stop packet sent: the newest state accepted by then.
    pub(crate) last_tick: u64,
    /// Tick of the state that acknowledged the stop; `null` without one.
    pub(crate) ack_tick: Option<u64>,
}

impl<B: Transport> Bridge<'_, B> {
    pub(crate) fn state_of(p: bridge::Packet) -> Option<wire::StateMsg> {
        match p.payload {
            Payload::State(s) => Some(s),
            _ => None,
        }
    }

    /// A command for the robot, within the joint limits (`dq`: the newest measured rates).
    pub(crate) fn send_command(&mut self, taken: &Taken, dq: &[f64], stamp_ns: u64) -> CommandMsg {
        let sim::Commands { arm, base, pc } = &taken.commands;
        let mut c = CommandMsg::from_bus(arm, base, pc, self.pc_every_period);
        // The robot's joint count, also before the first arm command (whose default has none):
        // the robot ignores a command for another count.
        c.n_joints = self.limits.joints() as u32;
        self.limits.apply(&mut c, dq);
        self.link.send(Payload::Command(c), stamp_ns);
        c
    }

    /// The robot's first state and its header, or `None` if stopped first.
    pub(crate) fn first_state(&mut self) -> Result<Option<(wire::StateMsg, wire::Header)>> {
        let t0 = deadline::now_ns();
        let timeout_ns = (self.cfg.startup_timeout_s * 1e9) as u64;
        loop {
            if self.shell.stopped() {
                return Ok(None);
            }
            self.link.wait_readable(100_000_000);
            if let Some(p) = self.link.recv_newest(deadline::now_ns())
                && let Payload::State(s) = p.payload
            {
                self.last_tick = s.tick;
                return Ok(Some((s, p.header)));
            }
            if deadline::now_ns() - t0 > timeout_ns {
                bail!(
                    "no valid state from the robot at {} within `[bridge] startup_timeout_s` = {} s (link: {})",
                    self.cfg.hardware_addr,
                    self.cfg.startup_timeout_s,
                    serde_json::to_string(self.link.counts()).unwrap_or_default()
                );
            }
        }
    }

    /// Stops the robot: the stop packet until a state with the stopped bit answers it. Each
    /// packet's `last_tick` is the newest state accepted by then ([`bridge::StopExchange`]).
    pub(crate) fn stop(&mut self, reason: StopReason) -> StopReport {
        let mut x = bridge::StopExchange::new(reason, self.last_tick);
        let t0 = Instant::now();
        let mut sent = 0;
        let mut last_sent = x.message().last_tick;
        while sent < STOP_TRIES {
            let msg = x.message();
            last_sent = msg.last_tick;
            self.link.send(Payload::Stop(msg), deadline::now_ns());
            sent += 1;
            let until = Instant::now() + STOP_RESEND;
            while Instant::now() < until {
                self.link.wait_readable(
                    until.saturating_duration_since(Instant::now()).as_nanos() as u64
                );
                while let Some(p) = self.link.recv(deadline::now_ns()) {
                    if let Payload::State(s) = p.payload
                        && x.state(&s)
                    {
                        self.last_tick = x.last_tick();
                        let ack_ms = t0.elapsed().as_secs_f64() * 1e3;
                        tracing::info!(?reason, ack_ms, "the robot acknowledged the stop");
                        return StopReport {
                            reason,
                            packets_sent: sent,
                            acknowledged: true,
                            ack_ms: Some(ack_ms),
                            last_tick: last_sent,
                            ack_tick: x.acknowledged(),
                        };
                    }
                }
            }
        }
        self.last_tick = x.last_tick();
        tracing::warn!(
            ?reason,
            "the robot at {} did not acknowledge the stop ({sent} packets); its own link watchdog must stop it",
            self.cfg.hardware_addr
        );
        StopReport {
            reason,
            packets_sent: sent,
            acknowledged: false,
            ack_ms: None,
            last_tick: last_sent,
            ack_tick: None,
        }
    }

    /// The recording's last period, or the guard's trip.
    pub(crate) fn finished(&self) -> Ending {
        if self.rec.trip.is_some() {
            Ending::Guard
        } else {
            Ending::Finished
        }
    }
}

/// The bridge node's `main`.
pub fn bridge_main() -> Result<()> {
    let args = <BridgeArgs as clap::Parser>::parse();
    let shell = NodeShell::start_with("bridge", args.node)?;
    let span = tracing::info_span!("node", node = "bridge");
    let _g = span.enter();
    let mut cfg = *shell.setup.bridge();
    if let Some(robot) = args.robot {
        if robot == cfg.bridge_addr {
            bail!("--robot {robot} is the bridge's own address (`[bridge] bridge_addr`)");
        }
        cfg.hardware_addr = robot;
    }
    let bus = Bus::open("bridge", &shell.args.prefix)?;
    run_bridge(&shell, cfg, bus)
}

/// A start the robot refused (silent, or off the start pose): the stop sent, the refusal told
/// to the launcher (`machine_line`: the run is the robot's failure, not a node that "exited
/// while starting"; the launcher waits for this process's exit, so for the files), then the
/// run's files written with the reason.
fn refuse_start<B: Transport>(mut b: Bridge<'_, B>, e: anyhow::Error) -> Result<()> {
    let stop = b.stop(StopReason::Failed);
    runtime::machine_line::start_refused("hardware", &e);
    b.finish(Ending::Failed(e), &stop, 0.0)
}

/// The bridge between the robot at `cfg`'s address and the controllers on `bus`: the start
/// check, the loop of `shell`'s mode, the stop, the files.
pub fn run_bridge<B: Transport>(
    shell: &NodeShell,
    cfg: bridge::BridgeConfig,
    bus: B,
) -> Result<()> {
    let mut b = Bridge::open(shell, cfg, bus)?;
    let _rt = runtime::node::realtime_setup("bridge");
    // Ready once the robot answers, from where the scenario starts: the link works both ways
    // before the run counts.
    let (first, first_header) = match b.first_state() {
        Ok(Some(s)) => s,
        Ok(None) => {
            b.stop(StopReason::Interrupted);
            return Ok(());
        }
        // Silent or refused at the start: the stop and the reason on the record all the same
        // (`summary.json`, `inputs.stop` and `failure`), with no period recorded.
        Err(e) => {
            return refuse_start(b, e);
        }
    };
    if let Err(e) = b.check_start(&first) {
        return refuse_start(b, e);
    }
    shell.ready("bridge");
    let start = Instant::now();
    let ending = match shell.args.mode {
        Mode::Lockstep => b.lockstep(first),
        Mode::Realtime => b.realtime(first, first_header),
    };
    let ending = ending.unwrap_or_else(Ending::Failed);
    // A controller's death ends the run through the launcher's SIGTERM: say so to the robot.
    let dead = b
        .inputs
        .robot
        .events()
        .any(|e| e.reason == plant::SafeReason::Dead);
    let reason = match &ending {
        Ending::Finished => StopReason::Finished,
        Ending::Guard => StopReason::Guard,
        Ending::Interrupted if dead => StopReason::ControllerDied,
        Ending::Interrupted => StopReason::Interrupted,
        Ending::Failed(_) => StopReason::Failed,
    };
    let stop = b.stop(reason);
    b.finish(ending, &stop, start.elapsed().as_secs_f64())
}

impl<'a, B: Transport> Bridge<'a, B> {
    /// The bus side (the plant's topics) and the link to the robot at `cfg`'s addresses.
    fn open(shell: &'a NodeShell, cfg: bridge::BridgeConfig, bus: B) -> Result<Self> {
        let setup = &shell.setup;
        let lockstep = shell.args.mode == Mode::Lockstep;
        let link = bridge::Link::bind(
            cfg.bridge_addr,
            cfg.hardware_addr,
            Kind::State,
            // Lock-step has its delays in `[channels]`, on virtual time.
            if lockstep { 0 } else { cfg.link_delay_ns() },
            cfg.in_flight(setup.t_m_s()),
        )
        .with_context(|| format!("binding the bridge address {}", cfg.bridge_addr))?;
        Ok(Bridge {
            shell,
            setup,
            cfg,
            state_out: bus.publisher::<PlantState>()?,
            inputs: PlantInputs::open(shell, &bus)?,
            bus,
            link,
            rec: Recording::create(shell)?,
            stats: LoopStats::new("bridge")?,
            limits: bridge::Limits::of_model(setup.model(), &setup.watchdog().safe_state),
            phase: bridge::RobotPhase::new((setup.t_m_s() * 1e9) as u64),
            pc_every_period: setup.pc_every_period(),
            last_tick: 0,
            prediction: None,
            skipped_periods: 0,
        })
    }

    /// The robot's first state against the scenario's `[initial]`, within the tolerances:
    /// every field off is named.
    fn check_start(&self, first: &wire::StateMsg) -> Result<()> {
        let setup = self.setup;
        let joint_names: Vec<String> = setup
            .model()
            .bodies
            .iter()
            .skip(1)
            .map(|body| body.joint_name.clone())
            .collect();
        let expected = setup.plant_unit().message();
        let tolerance = self.cfg.start_tolerance();
        let diffs = bridge::start_differences(&expected, first, &tolerance, &joint_names);
        if !diffs.is_empty() {
            bail!(
                "the robot at {} does not start where the scenario's `[initial]` says (tolerances `[bridge] start_tolerance_*`); refusing to start:\n  {}",
                self.cfg.hardware_addr,
                diffs.join("\n  ")
            );
        }
        Ok(())
    }
}
