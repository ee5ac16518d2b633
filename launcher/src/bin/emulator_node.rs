//! The hardware emulator: plays the robot on the far side of the bridge's UDP link, with the
//! plant's dynamics and its own clock (absolute `T_m` deadlines, like a robot's control
//! cycle). Each period it takes the newest valid command, integrates one `T_m` (or applies the
//! safe state when the link watchdog says commands stopped) and sends its state. It runs until
//! stopped: hardware does not end with the run.

use anyhow::{Context, Result};
use bridge::{Emulator, Kind, LinkHealth, Payload};
use launcher::node::{Mode, NodeShell};
use transport::{LoopStats, deadline};

fn main() -> Result<()> {
    let shell = NodeShell::start("emulator")?;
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
    let mut emu = Emulator::new(
        robot,
        setup.initial.clone(),
        t_m,
        plant::SafeState::default(),
        cfg.command_timeout_periods,
    );
    let mut stats = LoopStats::new("emulator")?;
    launcher::node::realtime_setup("emulator");
    shell.ready("emulator");
    if lockstep {
        shell.pin_lockstep("emulator");
        return lockstep_loop(&shell, &mut link, &mut emu);
    }
    let period = (t_m * 1e9) as u64;
    let mut next = deadline::aligned_start(period, bridge::EMULATOR_PHASE * period / 100);
    deadline::sleep_until(next);
    // Stamped with the deadline, so an added delay releases each state on the same grid.
    link.send(Payload::State(emu.state()), next);
    let mut health = emu.watchdog().health();
    let mut safe_periods = 0u64;
    let mut ages = [0u64; 4];
    let mut skipped = 0u64;
    while !shell.stopped() {
        next += period;
        deadline::sleep_until(next);
        let woke = deadline::now_ns();
        // Woken more than a period late (the host stalled, not the robot): the emulated robot's
        // clock pauses with it. Integrating the missed periods back to back would run them all
        // under a torque the controllers had no chance to update.
        if woke >= next + period {
            let missed = (woke - next) / period;
            next += missed * period;
            skipped += missed;
        }
        let newest = match link.recv_newest(woke) {
            Some(bridge::Packet {
                payload: Payload::Command(c),
                ..
            }) => Some(c),
            _ => None,
        };
        // Age of the torque about to act: 0 when computed from the state sent last period.
        if emu.watchdog().health() != LinkHealth::Waiting || newest.is_some() {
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
        link.send(Payload::State(emu.state()), next);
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
    }
    tracing::info!(ticks = emu.plant().tick(), "stopped");
    println!("timing {timing}");
    println!("done {}", emu.plant().tick());
    Ok(())
}

/// Lock-step: no clock, one step per command that answers the current state (its echo stamp
/// is that state's, or a repeat's); the state is repeated every [`REPEAT_NS`] until then, so a
/// bridge that starts later still gets it.
fn lockstep_loop(shell: &NodeShell, link: &mut bridge::Link, emu: &mut Emulator) -> Result<()> {
    let mut sent_at = deadline::now_ns();
    link.send(Payload::State(emu.state()), sent_at);
    let mut last_send = sent_at;
    while !shell.stopped() {
        link.wait_readable(REPEAT_NS);
        let now = deadline::now_ns();
        let mut answer = None;
        while let Some(p) = link.recv(now) {
            if let Payload::Command(c) = p.payload
                && p.header.echo_send_ns >= sent_at
            {
                answer = Some(c);
            }
        }
        if let Some(c) = answer {
            emu.period(Some(&c));
            sent_at = deadline::now_ns();
            link.send(Payload::State(emu.state()), sent_at);
            last_send = sent_at;
        } else if now - last_send >= REPEAT_NS {
            link.send(Payload::State(emu.state()), now);
            last_send = now;
        }
    }
    let timing = serde_json::json!({ "link": link.counts() });
    println!("timing {timing}");
    println!("done {}", emu.plant().tick());
    Ok(())
}

/// How often a lock-step emulator repeats a state nobody answered.
const REPEAT_NS: u64 = 100_000_000;
