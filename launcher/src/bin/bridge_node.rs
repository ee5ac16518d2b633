//! The bridge node: takes the plant's place on the bus and talks to the robot over UDP.
//!
//! The moment valid states arrive from the hardware it publishes the newest as `plant/state`:
//! with `[bridge] prediction = "model"` (the default) the state rolled forward over the
//! commands still in flight ([`bridge::Predictor`]), so that a delay on the link does not
//! enter the controllers' loops; with `"off"` the measurement itself. At the
//! [`bridge::SEND_PHASES`] of each `T_m` (after the controllers have published) it sends the
//! latest commands to the hardware when they are new, which applies them from its next period
//! on, as the simulated plant does. Nothing that fails the link's checks reaches the bus. It
//! records the run (the files of `launcher sim`) from what it measured: each state with the
//! commands sent in the period it arrived in. It ends after the scenario's periods, or with an
//! error when the hardware has been silent for `hardware_timeout_s`.
//!
//! In lock-step mode it runs the plant node's lock-step schedule instead, and the hardware (the
//! emulator) steps once per command: the recording is then `launcher sim`'s, byte for byte.

use anyhow::{Context, Result, bail};
use bridge::{CommandMsg, Kind, Payload, wire};
use launcher::node::{Mode, NodeShell, POLL, Trigger};
use launcher::plant_inputs::{PlantInputs, Taken};
use messages::PlantState;
use sim::{RunFiles, TickMaker, guard};
use std::time::{Duration, Instant};
use transport::{Bus, LoopStats, PLANT_FROM_ARM, PLANT_FROM_PASSIVITY, Wake, deadline};

/// A lock-step period that takes longer than this means a peer is gone.
const PEER_TIMEOUT: Duration = Duration::from_secs(5);

/// Predictions in a row that may fail for a round trip longer than the predictor rolls
/// before the run stops (a tenth of a second of states at 1 kHz).
const TOO_LONG_LIMIT: u32 = 100;

/// How long the bridge waits for the hardware's first state before giving up.
const STARTUP_TIMEOUT_NS: u64 = 10_000_000_000;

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

fn main() -> Result<()> {
    let shell = NodeShell::start("bridge")?;
    let span = tracing::info_span!("node", node = "bridge");
    let _g = span.enter();
    let setup = &shell.setup;
    let cfg = setup.file.bridge;
    let t_m = setup.file.t_m_s;
    let pc_fast = setup.pc_fast();
    let lockstep = shell.args.mode == Mode::Lockstep;
    let bus = Bus::open("bridge", &shell.args.prefix)?;
    let state_out = bus.publisher::<PlantState>()?;
    let mut inputs = PlantInputs::open(&shell, &bus)?;
    let mut link = bridge::Link::bind(
        cfg.bridge_addr,
        cfg.hardware_addr,
        Kind::State,
        // Lock-step has its delays in `[channels]`, on virtual time.
        if lockstep { 0 } else { cfg.link_delay_ns() },
        cfg.in_flight(t_m),
    )
    .with_context(|| format!("binding the bridge address {}", cfg.bridge_addr))?;
    let mut rec = Recording {
        setup,
        files: RunFiles::create(&shell.args.out, setup)?,
        maker: TickMaker::new(setup),
        last: None,
        trip: None,
    };
    let mut stats = LoopStats::new("bridge")?;
    launcher::node::realtime_setup("bridge");

    // A state published to the bus: the newest from the hardware, stamped on arrival.
    let publish = |s: &wire::StateMsg| -> Result<PlantState> {
        let mut m = s.to_plant();
        m.stamp_ns = deadline::now_ns();
        state_out.send(&m)?;
        Ok(m)
    };
    let state_of = |p: bridge::Packet| match p.payload {
        Payload::State(s) => Some(s),
        Payload::Command(_) => None,
    };

    // Ready once the hardware answers: the link works both ways before the run counts.
    let t0 = deadline::now_ns();
    let mut status;
    let mut pending = loop {
        if shell.stopped() {
            return Ok(());
        }
        link.wait_readable(100_000_000);
        if let Some(s) = link.recv_newest(deadline::now_ns()).and_then(state_of) {
            status = s.status;
            break Some(publish(&s)?);
        }
        if deadline::now_ns() - t0 > STARTUP_TIMEOUT_NS {
            bail!(
                "no valid state from the hardware at {} within {} s ({:?})",
                cfg.hardware_addr,
                STARTUP_TIMEOUT_NS / 1_000_000_000,
                link.counts()
            );
        }
    };
    shell.ready("bridge");
    let start = Instant::now();
    let mut silent = false;
    let mut prediction = None;
    let mut skipped_periods = 0;
    if lockstep {
        shell.pin_lockstep("bridge");
        // The schedule of `launcher sim`, the hardware stepping once per command: the plant
        // node's lock-step loop with the plant on the far side of the wire.
        let arm_wake = bus.notifier(Wake::Arm)?;
        let pc_wake = bus.notifier(Wake::Passivity)?;
        let wake = bus.listener(Wake::Plant)?;
        let (from_arm, from_pc) = (1u64 << PLANT_FROM_ARM, 1u64 << PLANT_FROM_PASSIVITY);
        let Some(mut state) = pending.take() else {
            bail!("no first state");
        };
        'run: while !shell.stopped() {
            state.stamp_ns = deadline::now_ns();
            state_out.send(&state)?;
            // As the plant node: on update periods the chain ends at the observer, otherwise
            // the arm and the observer both answer.
            let expect = if state.tick % u64::from(setup.ratio) == 0 {
                arm_wake.notify()?;
                from_pc
            } else {
                arm_wake.notify()?;
                pc_wake.notify()?;
                from_arm | from_pc
            };
            let asked = Instant::now();
            let mut got = 0;
            while got & expect != expect {
                got |= wake.wait_ids(POLL)?;
                if shell.stopped() {
                    break 'run;
                }
                if asked.elapsed() > PEER_TIMEOUT {
                    bail!(
                        "no answer from the controllers for {PEER_TIMEOUT:?} at tick {}",
                        state.tick
                    );
                }
            }
            let t0 = deadline::now_ns();
            let taken = inputs.take(&state, state.tick, &mut stats)?;
            let done = record(&mut rec, state, &inputs, &taken)?;
            let (a, b, p) = taken.commands;
            link.send(
                Payload::Command(CommandMsg::from_bus(&a, &b, &p, pc_fast)),
                deadline::now_ns(),
            );
            stats.work(t0, deadline::now_ns());
            if done {
                break;
            }
            // The hardware's answer: the next state (a repeat of this one is ignored).
            let asked = Instant::now();
            state = loop {
                link.wait_readable(POLL.as_nanos() as u64);
                if let Some(s) = link.recv_newest(deadline::now_ns()).and_then(state_of)
                    && s.tick == state.tick + 1
                {
                    break s.to_plant();
                }
                if shell.stopped() {
                    break 'run;
                }
                if asked.elapsed() > PEER_TIMEOUT {
                    silent = true;
                    break 'run;
                }
            };
        }
    } else {
        let period = (t_m * 1e9) as u64;
        let timeout_ns = (cfg.hardware_timeout_s * 1e9) as u64;
        let phases = bridge::SEND_PHASES.map(|p| p * period / 100);
        let mut period_start = deadline::aligned_start(period, 0);
        let mut phase = 0;
        let mut next = period_start + phases[0];
        let mut last_state_ns = deadline::now_ns();
        // The newest state from the hardware (what the input watchdog judges against), and
        // what the last send point sent (recorded with the state of its period).
        let mut current = pending;
        let mut sent = Taken::default();
        // The state the controllers see: the measurement rolled over the commands in flight.
        // With `--trigger state` the arm and the observer answer the bus's event, as with the
        // plant node.
        let events = match shell.args.trigger {
            Trigger::State => Some((bus.notifier(Wake::Arm)?, bus.notifier(Wake::Passivity)?)),
            Trigger::Deadline => None,
        };
        let mut skipped = 0u64;
        // Predictions in a row that the round trip made impossible (published as measured).
        let mut too_long = 0u32;
        let mut predictor = (cfg.prediction == bridge::Prediction::Model).then(|| {
            bridge::Predictor::new(
                setup.model.clone(),
                t_m,
                u64::from(cfg.max_prediction_periods),
            )
        });
        while !shell.stopped() {
            let wake = link.next_due().map_or(next, |d| d.min(next));
            let now = deadline::now_ns();
            if now < wake {
                link.wait_readable(wake - now);
            }
            let now = deadline::now_ns();
            link.flush(now);
            let mut done = false;
            // Every state that arrived is recorded; only the newest goes to the controllers
            // (after a late wake-up several come at once, and the older ones are superseded).
            let mut newest = None;
            while let Some(p) = link.recv(now) {
                let Payload::State(s) = p.payload else {
                    continue;
                };
                let mut m = s.to_plant();
                m.stamp_ns = deadline::now_ns();
                newest = Some((m, s.status, p.header));
                last_state_ns = now;
                if s.status != status {
                    if s.status & wire::STATUS_SAFE != 0 {
                        tracing::warn!(tick = s.tick, "the hardware reports its safe state");
                    } else {
                        tracing::info!(tick = s.tick, status = s.status, "hardware status");
                    }
                    status = s.status;
                }
                let newer = pending.map_or(rec.last, |p| Some(p.tick));
                if newer.is_none_or(|r| s.tick > r) {
                    // A state the last send point did not record (the bridge woke late): record it
                    // now, with the commands sent for it so far.
                    if let Some(old) = pending.replace(m) {
                        done = record(&mut rec, old, &inputs, &sent)?;
                        if done {
                            break;
                        }
                    }
                }
            }
            if let Some((m, robot_status, header)) = newest {
                // The next command goes out in the period that `period_start` begins (the
                // last send point of a period moves it on).
                let shown = match predictor.as_mut() {
                    Some(pr) if robot_status == 0 => {
                        match pr.predict(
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
                                    return Err(e).context(format!(
                                        "delay compensation, {TOO_LONG_LIMIT} states in a row"
                                    ));
                                }
                                Some(pr.pass(&m))
                            }
                        }
                    }
                    Some(pr) => Some(pr.pass(&m)),
                    None => Some(m),
                };
                if let Some(shown) = shown {
                    state_out.send(&shown)?;
                    if let Some((arm, pc)) = &events {
                        arm.notify()?;
                        pc.notify()?;
                    }
                    current = Some(shown);
                }
            }
            if done {
                break;
            }
            if now < next {
                continue;
            }
            // A send point: whatever is new goes to the hardware, through the channel
            // impairments and the input watchdog (a safe state is sent at every point: its
            // damping follows the state).
            let woke = now;
            if let Some(cur) = current {
                let taken = inputs.take(&cur, woke, &mut stats)?;
                let safe = inputs.guard.mask() != 0;
                if (taken.held.0.is_some() && taken.fresh) || safe {
                    let (a, b, p) = taken.commands;
                    let c = CommandMsg::from_bus(&a, &b, &p, pc_fast);
                    link.send(Payload::Command(c), next);
                    if let Some(pr) = predictor.as_mut() {
                        pr.sent(next, period_start / period, c);
                    }
                }
                sent = taken;
            }
            phase += 1;
            if phase < phases.len() {
                next = period_start + phases[phase];
                continue;
            }
            // The period's last send point: record the state it began with.
            if let Some(state) = pending.take()
                && record(&mut rec, state, &inputs, &sent)?
            {
                break;
            }
            if woke - last_state_ns > timeout_ns {
                silent = true;
                break;
            }
            stats.cycle(next, woke, deadline::now_ns(), period);
            period_start += period;
            // Woken a whole period late or more (the host stalled): go on from the current
            // period. Replaying the missed send points back to back would send stale commands
            // stamped with past deadlines, and tell the predictor they went out on time.
            let late = deadline::now_ns().saturating_sub(period_start);
            if late >= period {
                let missed = late / period;
                period_start += missed * period;
                skipped += missed;
            }
            phase = 0;
            next = period_start + phases[0];
        }
        prediction = predictor.map(|p| *p.stats());
        skipped_periods = skipped;
    }
    let Recording {
        files, last, trip, ..
    } = rec;
    let recorded = last;
    if let Some(t) = &trip {
        tracing::warn!("{t}; recording kept up to that point");
    }
    inputs.log_safe_events();
    let wall = start.elapsed().as_secs_f64();
    let k = recorded.map_or(0, |r| r + 1);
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
        failure: inputs.failure().or_else(|| {
            silent.then(|| sim::Failure {
                node: "hardware".into(),
                reason: "silent".into(),
                t_s: Some(k as f64 * t_m),
                status: None,
            })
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
                v
            })),
        )
        .with_context(|| format!("{}: writing the run's files", shell.args.out.display()))?;
    let link_counts = serde_json::to_string(&link.counts()).unwrap_or_default();
    tracing::info!(ticks = k, wall_s = wall, link = %link_counts, "done");
    println!("timing {timing}");
    println!("done {k}");
    if silent {
        bail!(
            "the hardware at {} sent no valid state for {} (recording kept up to tick {k})",
            cfg.hardware_addr,
            if lockstep {
                format!("{PEER_TIMEOUT:?}")
            } else {
                format!("{} s", cfg.hardware_timeout_s)
            }
        );
    }
    Ok(())
}
