//! The arm controller node: plant state in, joint torques out, every `T_m` (eqs. 2, 7, 15).

use anyhow::Result;
use launcher::node::{Mode, NodeShell, POLL, Staleness, Trigger};
use messages::{ArmCommand, PlantState};
use scenario::Channel;
use std::time::Duration;
use transport::{Bus, LoopStats, PLANT_FROM_ARM, Wake, deadline};

fn main() -> Result<()> {
    let shell = NodeShell::start("arm_ctrl")?;
    let span = tracing::info_span!("node", node = "arm_ctrl");
    let _g = span.enter();
    let setup = &shell.setup;
    let bus = Bus::open("arm_ctrl", &shell.args.prefix)?;
    let state_in = shell.subscriber::<PlantState>(&bus, Channel::StateToArm, 1)?;
    let out = bus.publisher::<ArmCommand>()?;
    let mut unit = setup.arm_unit();
    let mut state_ch = setup.channel::<PlantState>(Channel::StateToArm, shell.clock());
    let mut stale = Staleness::new("plant/state", setup.file.watchdog.stale_periods.into());
    let mut stats = LoopStats::new("arm_ctrl")?;
    // The newest period the plant has published (the tick this node's output belongs to).
    let mut tick = 0;
    match shell.args.mode {
        Mode::Lockstep => {
            shell.pin_lockstep("arm_ctrl");
            let wake = bus.listener(Wake::Arm)?;
            let (base, plant) = (bus.notifier(Wake::Base)?, bus.notifier(Wake::Plant)?);
            let ratio = u64::from(setup.ratio);
            shell.ready("arm_ctrl");
            while !shell.stopped() {
                if !wake.wait(POLL)? {
                    continue;
                }
                let t0 = deadline::now_ns();
                state_in.drain(|s| {
                    tick = s.tick;
                    state_ch.offer(s);
                })?;
                // Publish only what was computed from a fresh state; the plant holds the rest.
                let fresh = state_ch.poll(tick);
                if let Some(s) = fresh {
                    let mut cmd = unit.step(&s);
                    cmd.tick = tick;
                    out.send(&cmd)?;
                }
                stale.period(fresh.is_some(), "arm_ctrl");
                stats.work(t0, deadline::now_ns());
                // The base controller needs this period's arm command on its update periods.
                if tick % ratio == 0 {
                    base.notify()?;
                } else {
                    plant.notify_id(PLANT_FROM_ARM)?;
                }
            }
        }
        Mode::Realtime => {
            launcher::node::realtime_setup("arm_ctrl");
            let period = (setup.file.t_m_s * 1e9) as u64;
            let wake = match shell.args.trigger {
                Trigger::State => Some(bus.listener(Wake::Arm)?),
                Trigger::Deadline => None,
            };
            shell.ready("arm_ctrl");
            let mut next =
                deadline::aligned_start(period, launcher::node::ARM_PHASE * period / 100);
            // The plant period last answered (`--trigger state`).
            let mut answered: Option<u64> = None;
            while !shell.stopped() {
                // The reference a wake-up is measured against: the deadline, or the plant's
                // stamp of the state that woke it (none: a wake-up without news).
                let mut reference = if wake.is_some() { u64::MAX } else { next };
                match &wake {
                    Some(w) => {
                        if !w.wait(Duration::from_nanos(2 * period))? {
                            stale.period(false, "arm_ctrl");
                            stats.miss();
                            continue;
                        }
                    }
                    None => deadline::sleep_until(next),
                }
                let woke = deadline::now_ns();
                state_in.drain(|s| {
                    tick = s.tick;
                    if wake.is_some() {
                        reference = s.stamp_ns;
                    }
                    state_ch.offer(s);
                })?;
                // Only the newest delivered state is answered; older ones are not replayed.
                let fresh = state_ch.poll(woke);
                if let Some(s) = fresh {
                    let mut cmd = unit.step(&s);
                    cmd.tick = tick;
                    cmd.stamp_ns = deadline::now_ns();
                    out.send(&cmd)?;
                    // Woken by the state: the plant's periods it did not answer are skipped.
                    if wake.is_some() {
                        if let Some(last) = answered {
                            stats.skip(s.tick.saturating_sub(last + 1));
                        }
                        answered = Some(s.tick);
                    }
                }
                stale.period(fresh.is_some(), "arm_ctrl");
                let done = deadline::now_ns();
                stats.cycle(reference.min(woke), woke, done, period);
                let skipped;
                (next, skipped) = deadline::skip_missed(next + period, period, done);
                if wake.is_none() {
                    stats.skip(skipped);
                }
            }
        }
    }
    println!(
        "timing {}",
        launcher::node::report(&stats, &[(Channel::StateToArm, state_ch.counts)], &[&stale])
    );
    Ok(())
}
