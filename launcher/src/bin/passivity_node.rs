//! The passivity observer and controller node, every `T_m` (eqs. 19-21).

use anyhow::Result;
use impairment::ImpairedChannel;
use launcher::node::{Mode, NodeShell, POLL, Staleness, Trigger};
use messages::{BaseCommand, PcCommand, PlantState};
use passivity::PassivityUnit;
use scenario::Channel;
use std::time::Duration;
use transport::{Bus, LoopStats, PLANT_FROM_PASSIVITY, Publisher, Subscriber, Wake, deadline};

/// The node's ports and channels around the observer unit.
struct Observer {
    state_in: Subscriber<PlantState>,
    base_in: Subscriber<BaseCommand>,
    out: Publisher<PcCommand>,
    unit: PassivityUnit,
    state_ch: ImpairedChannel<PlantState>,
    base_ch: ImpairedChannel<BaseCommand>,
    stale: Staleness,
    warned: bool,
    /// The newest period the plant has published, and its stamp.
    tick: u64,
    state_stamp: u64,
}

impl Observer {
    /// One period at wall time `wall_ns` (`None` on virtual time, where now is the newest
    /// tick): take what arrived, and on a fresh state run the observer and publish.
    fn period(&mut self, wall_ns: Option<u64>) -> Result<()> {
        let (tick, stamp, state_ch) = (&mut self.tick, &mut self.state_stamp, &mut self.state_ch);
        self.state_in.drain(|s| {
            *tick = s.tick;
            *stamp = s.stamp_ns;
            state_ch.offer(s);
        })?;
        let base_ch = &mut self.base_ch;
        self.base_in.drain(|b| base_ch.offer(b))?;
        let now = wall_ns.unwrap_or(self.tick);
        self.base_ch.poll(now);
        let fresh = self.state_ch.poll(now);
        if let Some(s) = fresh {
            match self.unit.step(&s, &self.base_ch.held().unwrap_or_default()) {
                Ok(mut cmd) => {
                    cmd.tick = self.tick;
                    cmd.stamp_ns = wall_ns.map_or(0, |_| deadline::now_ns());
                    self.out.send(&cmd)?;
                }
                Err(e) if !self.warned => {
                    self.warned = true;
                    tracing::error!("{e}; the plant holds the last command");
                }
                Err(_) => {}
            }
        }
        self.stale.period(fresh.is_some(), "passivity");
        Ok(())
    }
}

fn main() -> Result<()> {
    let shell = NodeShell::start("passivity")?;
    let span = tracing::info_span!("node", node = "passivity");
    let _g = span.enter();
    let setup = &shell.setup;
    let clock = shell.clock();
    let bus = Bus::open("passivity", &shell.args.prefix)?;
    let mut node = Observer {
        state_in: shell.subscriber(&bus, Channel::StateToPassivity, 1)?,
        base_in: shell.subscriber(&bus, Channel::BaseToPassivity, 1)?,
        out: bus.publisher()?,
        unit: setup.passivity_unit(),
        state_ch: setup.channel(Channel::StateToPassivity, clock),
        base_ch: setup.channel(Channel::BaseToPassivity, clock),
        stale: Staleness::new("plant/state", setup.file.watchdog.stale_periods.into()),
        warned: false,
        tick: 0,
        state_stamp: 0,
    };
    let mut stats = LoopStats::new("passivity")?;
    match shell.args.mode {
        Mode::Lockstep => {
            shell.pin_lockstep("passivity");
            let wake = bus.listener(Wake::Passivity)?;
            let next = bus.notifier(Wake::Plant)?;
            shell.ready("passivity");
            while !shell.stopped() {
                if !wake.wait(POLL)? {
                    continue;
                }
                let t0 = deadline::now_ns();
                node.period(None)?;
                stats.work(t0, deadline::now_ns());
                next.notify_id(PLANT_FROM_PASSIVITY)?;
            }
        }
        Mode::Realtime => {
            launcher::node::realtime_setup("passivity");
            let t_m = (setup.file.t_m_s * 1e9) as u64;
            let wake = match shell.args.trigger {
                Trigger::State => Some(bus.listener(Wake::Passivity)?),
                Trigger::Deadline => None,
            };
            shell.ready("passivity");
            let mut next =
                deadline::aligned_start(t_m, launcher::node::PASSIVITY_PHASE * t_m / 100);
            // A state has been seen (`--trigger state` counts skips between states).
            let mut seen = false;
            while !shell.stopped() {
                match &wake {
                    Some(w) => {
                        if !w.wait(Duration::from_nanos(2 * t_m))? {
                            node.stale.period(false, "passivity");
                            stats.miss();
                            continue;
                        }
                    }
                    None => deadline::sleep_until(next),
                }
                let woke = deadline::now_ns();
                let before = node.tick;
                node.period(Some(woke))?;
                let reference = if wake.is_some() {
                    node.state_stamp
                } else {
                    next
                };
                let done = deadline::now_ns();
                stats.cycle(reference, woke, done, t_m);
                let skipped;
                (next, skipped) = deadline::skip_missed(next + t_m, t_m, done);
                // Woken by the state: the plant's periods it did not answer are skipped; on
                // deadlines, the deadlines it did not meet by a whole period.
                match &wake {
                    Some(_) if node.tick > before => {
                        if seen {
                            stats.skip(node.tick - before - 1);
                        }
                        seen = true;
                    }
                    Some(_) => {}
                    None => stats.skip(skipped),
                }
            }
        }
    }
    let channels = [
        (Channel::StateToPassivity, node.state_ch.counts),
        (Channel::BaseToPassivity, node.base_ch.counts),
    ];
    println!(
        "timing {}",
        launcher::node::report(&stats, &channels, &[&node.stale])
    );
    Ok(())
}
