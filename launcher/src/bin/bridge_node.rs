//! The bridge node: takes the plant's place on the bus and talks to the robot over UDP.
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

use anyhow::{Context, Result, anyhow, bail};
use bridge::{CommandMsg, Kind, Payload, StopMsg, StopReason, wire};
use clap::Parser;
use launcher::node::{Mode, NodeArgs, NodeShell, POLL, Trigger};
use launcher::plant_handover::PlantHandover;
use launcher::plant_inputs::{PlantInputs, Taken};
use messages::PlantState;
use sim::{RunFiles, TickMaker, guard};
use std::net::SocketAddr;
use std::time::{Duration, Instant};
use transport::{Bus, LoopStats, Publisher, deadline};

#[derive(Parser, Debug)]
struct Args {
    #[command(flatten)]
    node: NodeArgs,
    /// The robot: the address it receives commands on and sends its states from (overrides the
    /// scenario's `[bridge] hardware_addr`).
    #[arg(long, value_name = "ADDR:PORT")]
    robot: Option<SocketAddr>,
}

/// A lock-step period that takes longer than this means a peer is gone.
const PEER_TIMEOUT: Duration = Duration::from_secs(5);

/// Predictions in a row that may fail for a round trip longer than the predictor rolls
/// before the run stops (a tenth of a second of states at 1 kHz).
const TOO_LONG_LIMIT: u32 = 100;

/// Publish points a measurement may serve (rolled one period further each time) when no newer
/// one came: a robot whose clock runs slow, or a state that came a hair after the point.
/// Older than that, the robot counts as silent for the bus (nothing is published).
const MAX_REUSE: u32 = 2;

/// The stop packet is sent up to this many times, [`STOP_RESEND`] apart, until a state with
/// the stopped bit acknowledges it.
const STOP_TRIES: u32 = 20;
const STOP_RESEND: Duration = Duration::from_millis(5);

/// The send points (percent of `T_m`): the usual ones, and the ones used while the robot's
/// cycle sits on the first usual one.
const SEND_EARLY: [u64; 3] = bridge::SEND_PHASES;
const SEND_LATE: [u64; 3] = [80, 88, 95];

/// How a run through the bridge ended.
enum Ending {
    /// Its last period.
    Finished,
    /// The divergence guard tripped.
    Guard,
    /// SIGINT or SIGTERM.
    Interrupted,
    /// The bridge's own error.
    Failed(anyhow::Error),
}

/// The run's files as the bridge sees the run.
struct Recording<'a> {
    setup: &'a scenario::Setup,
    files: RunFiles,
    maker: TickMaker<'a>,
    /// Tick of the last state recorded.
    last: Option<u64>,
    trip: Option<sim::GuardTrip>,
}

/// Records `state` with the controllers' outputs and the commands sent for it (`taken`);
/// `true` when the run is over (its last period, or the divergence guard tripped).
fn record(
    rec: &mut Recording,
    state: PlantState,
    inputs: &PlantInputs,
    taken: &Taken,
) -> Result<bool> {
    let (arm, base, pc) = inputs.raw;
    let (_, b, p) = &taken.commands;
    let tick = rec
        .maker
        .make_from_message_applied(state, arm, base, pc, (b, p))
        .with_inputs(&inputs.guard, taken.held);
    rec.files.add(&tick)?;
    rec.last = Some(state.tick);
    rec.trip = guard(rec.setup, &tick);
    Ok(rec.trip.is_some() || state.tick + 1 >= rec.setup.ticks)
}

/// Everything the bridge's loops share.
struct Bridge<'a> {
    shell: &'a NodeShell,
    setup: &'a scenario::Setup,
    cfg: bridge::BridgeConfig,
    bus: Bus,
    state_out: Publisher<PlantState>,
    inputs: PlantInputs,
    link: bridge::Link,
    rec: Recording<'a>,
    stats: LoopStats,
    limits: bridge::Limits,
    phase: bridge::RobotPhase,
    pc_every_period: bool,
    /// The newest state received and its tick (for the stop packet).
    last_tick: u64,
    prediction: Option<bridge::PredictionStats>,
    skipped_periods: u64,
}

/// The stop as it went: what was sent and whether the robot acknowledged it.
#[derive(serde::Serialize)]
struct StopReport {
    reason: StopReason,
    packets_sent: u32,
    acknowledged: bool,
    /// From the first stop packet to the acknowledging state (ms); `null` without one.
    ack_ms: Option<f64>,
}

impl Bridge<'_> {
    fn state_of(p: bridge::Packet) -> Option<wire::StateMsg> {
        match p.payload {
            Payload::State(s) => Some(s),
            _ => None,
        }
    }

    /// A command for the robot, within the joint limits (`dq`: the newest measured rates).
    fn send_command(&mut self, taken: &Taken, dq: &[f64; 7], stamp_ns: u64) -> CommandMsg {
        let (a, b, p) = taken.commands;
        let mut c = CommandMsg::from_bus(&a, &b, &p, self.pc_every_period);
        self.limits.apply(&mut c, dq);
        self.link.send(Payload::Command(c), stamp_ns);
        c
    }

    /// The robot's first state and its header, or `None` if stopped first.
    fn first_state(&mut self) -> Result<Option<(wire::StateMsg, wire::Header)>> {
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

    /// Stops the robot: the stop packet until a state with the stopped bit answers it.
    fn stop(&mut self, reason: StopReason) -> StopReport {
        let msg = StopMsg {
            reason: reason.code(),
            last_tick: self.last_tick,
        };
        let t0 = Instant::now();
        let mut sent = 0;
        while sent < STOP_TRIES {
            self.link.send(Payload::Stop(msg), deadline::now_ns());
            sent += 1;
            let until = Instant::now() + STOP_RESEND;
            while Instant::now() < until {
                self.link.wait_readable(
                    until.saturating_duration_since(Instant::now()).as_nanos() as u64
                );
                while let Some(p) = self.link.recv(deadline::now_ns()) {
                    if let Payload::State(s) = p.payload
                        && s.status & wire::STATUS_STOPPED != 0
                    {
                        let ack_ms = t0.elapsed().as_secs_f64() * 1e3;
                        tracing::info!(?reason, ack_ms, "the robot acknowledged the stop");
                        return StopReport {
                            reason,
                            packets_sent: sent,
                            acknowledged: true,
                            ack_ms: Some(ack_ms),
                        };
                    }
                }
            }
        }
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
        }
    }

    /// Lock-step: the plant node's schedule with the plant on the far side of the wire.
    fn lockstep(&mut self, first: wire::StateMsg) -> Result<Ending> {
        self.shell.pin_lockstep("bridge");
        let setup = self.setup;
        let handover = PlantHandover::lockstep(setup, &self.bus)?;
        let mut state = first.to_plant();
        loop {
            if self.shell.stopped() {
                return Ok(Ending::Interrupted);
            }
            state.stamp_ns = deadline::now_ns();
            self.state_out.send(&state)?;
            // As the plant node: the schedule's hand-over for this period.
            let expect = handover.start_period(state.tick)?;
            let asked = Instant::now();
            let mut got = 0;
            while got & expect != expect {
                got |= handover.wait_answers(POLL)?;
                if self.shell.stopped() {
                    return Ok(Ending::Interrupted);
                }
                if asked.elapsed() > PEER_TIMEOUT {
                    bail!(
                        "no answer from the controllers for {PEER_TIMEOUT:?} at tick {}",
                        state.tick
                    );
                }
            }
            let t0 = deadline::now_ns();
            let taken = self.inputs.take(&state, state.tick, &mut self.stats)?;
            let done = record(&mut self.rec, state, &self.inputs, &taken)?;
            self.send_command(&taken, &state.dq, deadline::now_ns());
            self.stats.work(t0, deadline::now_ns());
            if done {
                return Ok(self.finished());
            }
            // The hardware's answer: the next state (a repeat of this one is ignored).
            let asked = Instant::now();
            state = loop {
                self.link.wait_readable(POLL.as_nanos() as u64);
                if let Some(s) = self
                    .link
                    .recv_newest(deadline::now_ns())
                    .and_then(Self::state_of)
                    && s.tick == state.tick + 1
                {
                    self.last_tick = s.tick;
                    break s.to_plant();
                }
                if self.shell.stopped() {
                    return Ok(Ending::Interrupted);
                }
                if asked.elapsed() > PEER_TIMEOUT {
                    bail!(
                        "the robot at {} sent no valid state for {PEER_TIMEOUT:?} (recording kept up to tick {})",
                        self.cfg.hardware_addr,
                        state.tick
                    );
                }
            };
        }
    }

    /// The recording's last period, or the guard's trip.
    fn finished(&self) -> Ending {
        if self.rec.trip.is_some() {
            Ending::Guard
        } else {
            Ending::Finished
        }
    }

    /// Real time: publish at the start of each bus period, send at the send points.
    fn realtime(&mut self, first: wire::StateMsg, first_header: wire::Header) -> Result<Ending> {
        let setup = self.setup;
        let cfg = self.cfg;
        let period = (setup.file.t_m_s * 1e9) as u64;
        let timeout_ns = (cfg.hardware_timeout_s * 1e9) as u64;
        let mut send_phases = SEND_EARLY;
        // Points of a period: 0 publishes, 1.. send.
        let point_ns = |i: usize, phases: &[u64; 3]| {
            if i == 0 {
                0
            } else {
                phases[i - 1] * period / 100
            }
        };
        let mut period_start = deadline::aligned_start(period, 0);
        let mut point = 0usize;
        let mut next = period_start;
        let mut last_state_ns = deadline::now_ns();
        // The newest measurement (with its header), how often it was used, and the state not
        // yet recorded.
        let mut newest: (PlantState, u32, wire::Header) =
            (first.to_plant(), first.status, first_header);
        let mut uses = 0u32;
        let mut pending = Some(first.to_plant());
        let mut status = first.status;
        // The state the controllers see, for the input watchdog and the safe state's damping.
        let mut current: Option<PlantState> = None;
        // What the last send point took (recorded with the state of its period).
        let mut sent = Taken::default();
        let events = match self.shell.args.trigger {
            Trigger::State => Some(PlantHandover::state_event(setup, &self.bus)?),
            Trigger::Deadline => None,
        };
        let mut too_long = 0u32;
        let mut predictor = (cfg.prediction == bridge::Prediction::Model).then(|| {
            bridge::Predictor::new(
                setup.model.clone(),
                setup.file.t_m_s,
                u64::from(cfg.max_prediction_periods),
            )
        });
        let ending = loop {
            if self.shell.stopped() {
                break Ending::Interrupted;
            }
            let wake = self.link.next_due().map_or(next, |d| d.min(next));
            let now = deadline::now_ns();
            if now < wake {
                self.link.wait_readable(wake - now);
            }
            let now = deadline::now_ns();
            self.link.flush(now);
            // Every state that arrived is recorded; only the newest is published.
            let mut done = false;
            while let Some(p) = self.link.recv(now) {
                let Payload::State(s) = p.payload else {
                    continue;
                };
                self.phase.arrival(now);
                last_state_ns = now;
                self.last_tick = s.tick;
                if s.status != status {
                    if s.status & wire::STATUS_SAFE != 0 {
                        tracing::warn!(tick = s.tick, "the robot reports its safe state");
                    } else {
                        tracing::info!(tick = s.tick, status = s.status, "robot status");
                    }
                    status = s.status;
                }
                // Which bridge period's command the robot adopted, against its tick.
                if s.status == 0 && p.header.echo_send_ns != 0 {
                    let offset = s.tick as i64
                        - (p.header.echo_send_ns / period) as i64
                        - p.header.echo_age_periods(period) as i64;
                    if self.phase.offset(offset, period_start / period) {
                        send_phases = if send_phases == SEND_EARLY {
                            SEND_LATE
                        } else {
                            SEND_EARLY
                        };
                        tracing::info!(
                            tick = s.tick,
                            send_phase = send_phases[0],
                            "the robot's cycle sits on the send point: moved it"
                        );
                    }
                }
                let m = s.to_plant();
                newest = (m, s.status, p.header);
                uses = 0;
                let newer = pending.map_or(self.rec.last, |p| Some(p.tick));
                if newer.is_none_or(|r| s.tick > r) {
                    // A state the last send point did not record (the bridge woke late, or the
                    // robot's clock is fast): record it now, with the commands sent so far.
                    if let Some(old) = pending.replace(m) {
                        done = record(&mut self.rec, old, &self.inputs, &sent)?;
                        if done {
                            break;
                        }
                    }
                }
            }
            if done {
                break self.finished();
            }
            if now < next {
                continue;
            }
            let woke = now;
            if point == 0 {
                // The publish point: the state from which this period's command will act.
                if uses < MAX_REUSE {
                    let (m, robot_status, header) = newest;
                    let mut m = m;
                    m.stamp_ns = deadline::now_ns();
                    let shown = match predictor.as_mut() {
                        Some(pr) if robot_status == 0 => match pr.predict(
                            &m,
                            header.echo_send_ns,
                            header.echo_age_periods(period),
                            period_start / period,
                        ) {
                            Ok(shown) => {
                                too_long = 0;
                                shown
                            }
                            // Once (a stall, a burst) the measurement goes out as it is; a
                            // round trip that stays too long stops the run.
                            Err(e) => {
                                too_long += 1;
                                if too_long >= TOO_LONG_LIMIT {
                                    self.prediction = Some(*pr.stats());
                                    return Err(anyhow::Error::new(e).context(format!(
                                        "delay compensation, {TOO_LONG_LIMIT} states in a row"
                                    )));
                                }
                                Some(pr.pass(&m))
                            }
                        },
                        Some(pr) if uses == 0 => Some(pr.pass(&m)),
                        Some(_) => None,
                        None => (uses == 0).then_some(m),
                    };
                    uses += 1;
                    if let Some(shown) = shown {
                        self.state_out.send(&shown)?;
                        if let Some(e) = &events {
                            e.announce_state()?;
                        }
                        current = Some(shown);
                    }
                }
            } else if let Some(cur) = current {
                // A send point: whatever is new goes to the robot, through the channel
                // impairments and the input watchdog (a safe state is sent at every point:
                // its damping follows the state).
                let taken = self.inputs.take(&cur, woke, &mut self.stats)?;
                let safe = self.inputs.guard.mask() != 0;
                if (taken.held.0.is_some() && taken.fresh) || safe {
                    let dq = newest.0.dq;
                    let c = self.send_command(&taken, &dq, next);
                    if let Some(pr) = predictor.as_mut() {
                        pr.sent(next, period_start / period, c);
                    }
                }
                sent = taken;
            }
            point += 1;
            if point <= send_phases.len() {
                next = period_start + point_ns(point, &send_phases);
                continue;
            }
            // The period's last send point: record the state it began with.
            if let Some(state) = pending.take()
                && record(&mut self.rec, state, &self.inputs, &sent)?
            {
                break self.finished();
            }
            if woke.saturating_sub(last_state_ns) > timeout_ns {
                break Ending::Failed(anyhow!(
                    "the robot at {} sent no valid state for {} s (`[bridge] hardware_timeout_s`; recording kept up to tick {})",
                    cfg.hardware_addr,
                    cfg.hardware_timeout_s,
                    self.rec.last.map_or(0, |r| r + 1)
                ));
            }
            self.stats.cycle(next, woke, deadline::now_ns(), period);
            period_start += period;
            // Woken a whole period late or more (the host stalled): go on from the current
            // period. Replaying the missed points back to back would send stale commands
            // stamped with past deadlines, and tell the predictor they went out on time.
            let late = deadline::now_ns().saturating_sub(period_start);
            if late >= period {
                let missed = late / period;
                period_start += missed * period;
                self.skipped_periods += missed;
            }
            point = 0;
            next = period_start;
        };
        self.prediction = predictor.map(|p| *p.stats());
        Ok(ending)
    }
}

fn main() -> Result<()> {
    let args = Args::parse();
    let shell = NodeShell::start_with("bridge", args.node)?;
    let span = tracing::info_span!("node", node = "bridge");
    let _g = span.enter();
    let setup = &shell.setup;
    let mut cfg = setup.file.bridge;
    if let Some(robot) = args.robot {
        if robot == cfg.bridge_addr {
            bail!("--robot {robot} is the bridge's own address (`[bridge] bridge_addr`)");
        }
        cfg.hardware_addr = robot;
    }
    let lockstep = shell.args.mode == Mode::Lockstep;
    let bus = Bus::open("bridge", &shell.args.prefix)?;
    let state_out = bus.publisher::<PlantState>()?;
    let inputs = PlantInputs::open(&shell, &bus)?;
    let link = bridge::Link::bind(
        cfg.bridge_addr,
        cfg.hardware_addr,
        Kind::State,
        // Lock-step has its delays in `[channels]`, on virtual time.
        if lockstep { 0 } else { cfg.link_delay_ns() },
        cfg.in_flight(setup.file.t_m_s),
    )
    .with_context(|| format!("binding the bridge address {}", cfg.bridge_addr))?;
    let rec = Recording {
        setup,
        files: RunFiles::create(&shell.args.out, setup)?,
        maker: TickMaker::new(setup),
        last: None,
        trip: None,
    };
    let mut b = Bridge {
        shell: &shell,
        setup,
        cfg,
        bus,
        state_out,
        inputs,
        link,
        rec,
        stats: LoopStats::new("bridge")?,
        limits: bridge::Limits::of_model(&setup.model, &setup.file.watchdog.safe_state),
        phase: bridge::RobotPhase::new((setup.file.t_m_s * 1e9) as u64),
        pc_every_period: setup.pc_every_period(),
        last_tick: 0,
        prediction: None,
        skipped_periods: 0,
    };
    launcher::node::realtime_setup("bridge");

    // Ready once the robot answers, from where the scenario starts: the link works both ways
    // before the run counts.
    let (first, first_header) = match b.first_state() {
        Ok(Some(s)) => s,
        Ok(None) => {
            b.stop(StopReason::Interrupted);
            return Ok(());
        }
        Err(e) => {
            b.stop(StopReason::Failed);
            return Err(e);
        }
    };
    let joint_names: Vec<String> = setup
        .model
        .bodies
        .iter()
        .skip(1)
        .map(|body| body.joint_name.clone())
        .collect();
    let expected = setup.plant_unit().message();
    let diffs = bridge::start_differences(&expected, &first, &cfg.start_tolerance(), &joint_names);
    if !diffs.is_empty() {
        b.stop(StopReason::Failed);
        bail!(
            "the robot at {} does not start where the scenario's `[initial]` says (tolerances `[bridge] start_tolerance_*`); refusing to start:\n  {}",
            cfg.hardware_addr,
            diffs.join("\n  ")
        );
    }
    shell.ready("bridge");
    let start = Instant::now();
    let ending = if lockstep {
        b.lockstep(first)
    } else {
        b.realtime(first, first_header)
    };
    let ending = ending.unwrap_or_else(Ending::Failed);
    // A controller's death ends the run through the launcher's SIGTERM: say so to the robot.
    let dead = b
        .inputs
        .guard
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

    let Bridge {
        rec,
        inputs,
        link,
        stats,
        limits,
        phase,
        prediction,
        skipped_periods,
        ..
    } = b;
    let Recording {
        files, last, trip, ..
    } = rec;
    if let Some(t) = &trip {
        tracing::warn!("{t}; recording kept up to that point");
    }
    inputs.log_safe_events();
    let wall = start.elapsed().as_secs_f64();
    let k = last.map_or(0, |r| r + 1);
    let mut timing = stats.to_json();
    if let Some(obj) = timing.as_object_mut() {
        obj.insert("link".into(), serde_json::to_value(link.counts())?);
        if let Some(p) = &prediction {
            obj.insert("prediction".into(), serde_json::to_value(p)?);
        }
        obj.insert("skipped_periods".into(), skipped_periods.into());
    }
    // How the run ended, by the same rule as the plant node's (`sim::RunEnd`).
    let end = sim::RunEnd {
        interrupted: shell.interruption(&files),
        failure: inputs.failure().or_else(|| match &ending {
            // The bridge's own failures are the robot's side: silent, refused at the start,
            // out of the predictor's range.
            Ending::Failed(e) => Some(sim::Failure {
                node: "hardware".into(),
                reason: e.to_string(),
                t_s: Some(k as f64 * setup.file.t_m_s),
                status: None,
            }),
            _ => None,
        }),
        trip,
    };
    files
        .finish(
            setup,
            end,
            wall,
            Some(("inputs", {
                let mut v = inputs.report();
                v["link"] = serde_json::to_value(link.counts())?;
                if let Some(p) = &prediction {
                    v["prediction"] = serde_json::to_value(p)?;
                }
                v["limits"] = serde_json::to_value(limits.counts())?;
                v["robot_phase"] = if lockstep {
                    serde_json::Value::Null
                } else {
                    serde_json::to_value(phase.stats())?
                };
                v["robot"] = cfg.hardware_addr.to_string().into();
                v["stop"] = serde_json::to_value(&stop)?;
                v
            })),
        )
        .with_context(|| format!("{}: writing the run's files", shell.args.out.display()))?;
    let link_counts = serde_json::to_string(&link.counts()).unwrap_or_default();
    tracing::info!(ticks = k, wall_s = wall, link = %link_counts, "done");
    println!("timing {timing}");
    println!("done {k}");
    match ending {
        Ending::Failed(e) => Err(e),
        _ => Ok(()),
    }
}
