//! The hardware emulator: plays the robot on the far side of the bridge's UDP link, with the
//! plant's dynamics and a clock of its own (absolute `T_m` deadlines, like a robot's control
//! cycle), at any phase against the bridge host's grid (`--phase`) and running fast or slow
//! (`--drift-ppm`), as a real robot's crystal does. Each cycle it takes the newest valid command,
//! integrates one `T_m` under it (or applies the safe state when the link watchdog says
//! commands stopped, or a stop packet came) and sends the state that ends the period. It runs
//! until stopped: hardware does not end with the run.

use anyhow::{Context, Result, bail};
use bridge::{Emulator, Kind, LinkHealth, Payload};
use clap::Parser;
use launcher::node::{Mode, NodeArgs, NodeShell};
use transport::{LoopStats, deadline};

#[derive(Parser, Debug)]
struct Args {
    #[command(flatten)]
    node: NodeArgs,
    /// Real time: where the robot's cycle starts on the host's `T_m` grid, as a fraction of
    /// `T_m` in [0, 1) (the bus's period starts at 0, the arm reads at 0.2).
    #[arg(long, default_value_t = bridge::EMULATOR_PHASE as f64 / 100.0)]
    phase: f64,
    /// Real time: the robot's clock runs this many parts per million fast (negative: slow)
    /// against the host's: its period is `T_m / (1 + ppm 1e-6)` of host time, and its stamps
    /// count its own periods. Within +-1000.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    drift_ppm: f64,
    /// Real time: play a robot that reports first and acts after, as a physical one does: each
    /// cycle it sends the state the last period ended in, then takes the newest command and
    /// applies it over the coming period (reported a cycle later). The default integrates the
    /// period under the newest command at once and reports its end in the same cycle.
    #[arg(long)]
    report_first: bool,
    /// Real time, started by hand as an external robot: run the robot's cycle under SCHED_FIFO
    /// at this priority (1-99) with its memory locked, as a robot's own controller runs. Started
    /// by `launcher run`, the launcher's plan applies and this is not needed.
    #[arg(long)]
    rt_priority: Option<i32>,
}

/// The robot's clock at power-up (ns): any epoch will do, the bridge never compares clocks;
/// not 0, which the header reserves for "nothing received yet".
const ROBOT_EPOCH_NS: u64 = 1_000_000_000;

fn main() -> Result<()> {
    let args = Args::parse();
    if !(args.phase.is_finite() && (0.0..1.0).contains(&args.phase)) {
        bail!(
            "--phase must be within 0 and 1 (a fraction of T_m), got {}",
            args.phase
        );
    }
    if !(args.drift_ppm.is_finite() && args.drift_ppm.abs() <= 1000.0) {
        bail!(
            "--drift-ppm must be within -1000 and 1000, got {}",
            args.drift_ppm
        );
    }
    if let Some(p) = args.rt_priority
        && !(1..=99).contains(&p)
    {
        bail!("--rt-priority must be within 1 and 99 (SCHED_FIFO), got {p}");
    }
    let shell = NodeShell::start_with("emulator", args.node)?;
    let span = tracing::info_span!("node", node = "emulator");
    let _g = span.enter();
    let setup = &shell.setup;
    let lockstep = shell.args.mode == Mode::Lockstep;
    let cfg = setup.file.bridge;
    let t_m = setup.file.t_m_s;
    let mut link = bridge::Link::bind(
        cfg.hardware_addr,
        cfg.bridge_addr,
        Kind::Command,
        if lockstep { 0 } else { cfg.link_delay_ns() },
        cfg.in_flight(t_m),
    )
    .with_context(|| format!("binding the hardware address {}", cfg.hardware_addr))?;
    // The robot the emulator plays: the scenario's, or one whose arm is heavier or lighter
    // than the model the controllers and the bridge's predictor use (`emulator_mass_scale`).
    let mut robot = setup.model.clone();
    if cfg.emulator_mass_scale != 1.0 {
        for body in robot.bodies.iter_mut().skip(1) {
            body.inertia.scale(cfg.emulator_mass_scale);
        }
        tracing::warn!(
            scale = cfg.emulator_mass_scale,
            "the emulated arm's masses and inertias differ from the model's"
        );
    }
    // The robot's safe state: the scenario's `[watchdog.safe_state]` gains.
    let mut emu = Emulator::new(
        robot,
        setup.initial.clone(),
        t_m,
        setup.file.watchdog.safe_state,
        cfg.command_timeout_periods,
    );
    let mut stats = LoopStats::new("emulator")?;
    match args.rt_priority {
        Some(p) => {
            transport::deadline::tighten_timer_slack();
            let plan = launcher::rt_sched::Plan {
                priority: Some(p),
                cpus: None,
                mlock: true,
            };
            launcher::rt_sched::apply("emulator", &plan);
        }
        None => launcher::node::realtime_setup("emulator"),
    }
    shell.ready("emulator");
    if lockstep {
        shell.pin_lockstep("emulator");
        return lockstep_loop(&shell, &mut link, &mut emu);
    }
    let period = (t_m * 1e9) as u64;
    // Host time of the robot's cycle `n`: its own period, drifted, from a start at `phase`.
    let host_period = period as f64 / (1.0 + args.drift_ppm * 1e-6);
    let start = deadline::aligned_start(period, (args.phase * period as f64) as u64);
    let host_at = |n: u64| start + (n as f64 * host_period) as u64;
    // The robot's own clock at cycle `n`: what it stamps its packets with.
    let robot_at = |n: u64| ROBOT_EPOCH_NS + n * period;
    // The stamp a command adopted at cycle `n` is received with (`echo_recv_ns`): `send_ns -
    // echo_recv_ns` of a state must count the periods the echoed command acted before the
    // period the state ends. Reporting at once, that is the adopting cycle; reporting first,
    // the state that period ends goes out a cycle later, so the cycle after it.
    let adopt_stamp = |n: u64| robot_at(if args.report_first { n + 1 } else { n });
    let mut n = 0u64;
    deadline::sleep_until(host_at(n));
    link.send_stamped(Payload::State(emu.state()), robot_at(n), host_at(n));
    let mut health = emu.watchdog().health();
    let mut safe_periods = 0u64;
    let mut ages = [0u64; 4];
    let mut skipped = 0u64;
    let mut stop_logged = false;
    let mut grace = Grace::default();
    while !grace.over(&shell) {
        n += 1;
        let next = host_at(n);
        deadline::sleep_until(next);
        let woke = deadline::now_ns();
        // Woken more than a period late (the host stalled, not the robot): the emulated robot's
        // dynamics pause with it (its clock goes on). Integrating the missed periods back to
        // back would run them all under a torque the controllers had no chance to update.
        if woke as f64 >= next as f64 + host_period {
            let missed = ((woke - next) as f64 / host_period) as u64;
            n += missed;
            skipped += missed;
        }
        if args.report_first {
            // The end of the period the last cycle began (released on the host's grid when
            // the link has an added delay).
            link.send_stamped(Payload::State(emu.state()), robot_at(n), host_at(n));
            grace.sent(&emu);
        }
        // Every valid packet since the last cycle: the newest command counts, a stop for good.
        let mut newest = None;
        while let Some(p) = link.recv(adopt_stamp(n)) {
            match p.payload {
                Payload::Command(c) => newest = Some(c),
                Payload::Stop(s) => emu.stop(&s),
                Payload::State(_) => {}
            }
        }
        if let (Some((s, tick)), false) = (emu.stopped(), stop_logged) {
            tracing::warn!(
                tick,
                reason = ?bridge::StopReason::from_code(s.reason),
                "stop received: safe state until restarted"
            );
            stop_logged = true;
        }
        // Age of the torque about to act: 0 when computed from the state sent last period.
        if emu.stopped().is_none()
            && (emu.watchdog().health() != LinkHealth::Waiting || newest.is_some())
        {
            let held = newest.map_or(emu.applied().arm_state_tick, |c| c.arm_state_tick);
            let age = emu.plant().tick().saturating_sub(held) as usize;
            ages[age.min(ages.len() - 1)] += 1;
        }
        let h = emu.period(newest.as_ref());
        if h != health {
            match h {
                LinkHealth::Lost => tracing::warn!(
                    tick = emu.plant().tick(),
                    "no valid command for {} periods: safe state",
                    cfg.command_timeout_periods
                ),
                _ => tracing::info!(
                    tick = emu.plant().tick(),
                    "commands received: following them"
                ),
            }
            health = h;
        }
        if h == LinkHealth::Lost {
            safe_periods += 1;
        }
        if !args.report_first {
            // Released on the host's grid when the link has an added delay.
            link.send_stamped(Payload::State(emu.state()), robot_at(n), host_at(n));
            grace.sent(&emu);
        }
        stats.cycle(next, woke, deadline::now_ns(), period);
    }
    let mut timing = stats.to_json();
    if let Some(obj) = timing.as_object_mut() {
        obj.insert("link".into(), serde_json::to_value(link.counts())?);
        obj.insert("safe_state_periods".into(), safe_periods.into());
        obj.insert("watchdog_trips".into(), emu.watchdog().trips().into());
        // Periods whose torque was computed from the state 0, 1, 2 and 3+ periods old.
        obj.insert("torque_age_periods".into(), serde_json::json!(ages));
        obj.insert("skipped_periods".into(), skipped.into());
        obj.insert("phase".into(), args.phase.into());
        obj.insert("drift_ppm".into(), args.drift_ppm.into());
        obj.insert("report_first".into(), args.report_first.into());
        report_end(obj, &emu);
    }
    tracing::info!(ticks = emu.plant().tick(), "stopped");
    println!("timing {timing}");
    println!("done {}", emu.plant().tick());
    Ok(())
}

/// What the robot saw of the end, for the timing report: the stop obeyed and the largest
/// torques applied.
fn report_end(obj: &mut serde_json::Map<String, serde_json::Value>, emu: &Emulator) {
    obj.insert(
        "stop".into(),
        match emu.stopped() {
            Some((s, tick)) => serde_json::json!({
                "reason": bridge::StopReason::from_code(s.reason),
                "code": s.reason,
                "tick": tick,
            }),
            None => serde_json::Value::Null,
        },
    );
    obj.insert(
        "max_abs_tau_nm".into(),
        serde_json::json!(emu.max_abs_tau()),
    );
}

/// Lock-step: no clock, one step per command that answers the current state (its echo stamp
/// is that state's, or a repeat's); the state is repeated every [`REPEAT_NS`] until then, so a
/// bridge that starts later still gets it. A stop is answered at once with the stopped state.
fn lockstep_loop(shell: &NodeShell, link: &mut bridge::Link, emu: &mut Emulator) -> Result<()> {
    let mut sent_at = deadline::now_ns();
    link.send(Payload::State(emu.state()), sent_at);
    let mut last_send = sent_at;
    let mut grace = Grace::default();
    while !grace.over(shell) {
        link.wait_readable(REPEAT_NS.min(GRACE_NS / 10));
        let now = deadline::now_ns();
        let mut answer = None;
        let mut stop = false;
        while let Some(p) = link.recv(now) {
            match p.payload {
                Payload::Command(c) if p.header.echo_send_ns >= sent_at => answer = Some(c),
                Payload::Stop(s) => {
                    emu.stop(&s);
                    stop = true;
                }
                _ => {}
            }
        }
        if stop {
            tracing::warn!(
                tick = emu.plant().tick(),
                "stop received: safe state until restarted"
            );
            last_send = deadline::now_ns();
            link.send(Payload::State(emu.state()), last_send);
            grace.sent(emu);
        } else if let Some(c) = answer
            && emu.stopped().is_none()
        {
            emu.period(Some(&c));
            sent_at = deadline::now_ns();
            link.send(Payload::State(emu.state()), sent_at);
            last_send = sent_at;
        } else if now - last_send >= REPEAT_NS {
            link.send(Payload::State(emu.state()), now);
            last_send = now;
        }
    }
    let mut timing = serde_json::json!({ "link": link.counts() });
    if let Some(obj) = timing.as_object_mut() {
        report_end(obj, emu);
    }
    println!("timing {timing}");
    println!("done {}", emu.plant().tick());
    Ok(())
}

/// How long the emulator goes on after SIGINT or SIGTERM (ns), waiting for the bridge's stop:
/// a Ctrl-C reaches every process of the terminal at once, and a robot does not end with the
/// bridge host's signal, so it obeys the stop the bridge sends as it ends.
const GRACE_NS: u64 = 500_000_000;

/// The end of the emulator's loop: a signal, then a state that acknowledges the stop sent, or
/// [`GRACE_NS`].
#[derive(Default)]
struct Grace {
    until: Option<u64>,
    /// A state with the stopped bit went out.
    acknowledged: bool,
}

impl Grace {
    fn over(&mut self, shell: &NodeShell) -> bool {
        if !shell.stopped() {
            return false;
        }
        let until = *self.until.get_or_insert(deadline::now_ns() + GRACE_NS);
        self.acknowledged || deadline::now_ns() > until
    }

    /// `emu`'s state just went out.
    fn sent(&mut self, emu: &Emulator) {
        self.acknowledged |= emu.state().status & bridge::wire::STATUS_STOPPED != 0;
    }
}

/// How often a lock-step emulator repeats a state nobody answered.
const REPEAT_NS: u64 = 100_000_000;
