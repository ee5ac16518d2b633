//! The base controller node: every `T_b`, the base wrench of eq. (16), held by its receivers.

use anyhow::Result;
use impairment::ImpairedChannel;
use launcher::node::{Mode, NodeShell, POLL, Staleness};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use scenario::Channel;
use transport::{Bus, LoopStats, Subscriber, Wake, deadline};

/// The three inputs of the base controller, each through its channel.
struct BaseInputs {
    state_in: Subscriber<PlantState>,
    arm_in: Subscriber<ArmCommand>,
    pc_in: Subscriber<PcCommand>,
    state: ImpairedChannel<PlantState>,
    arm: ImpairedChannel<ArmCommand>,
    pc: ImpairedChannel<PcCommand>,
    /// The newest period the plant has published.
    tick: u64,
}

impl BaseInputs {
    /// Takes everything that arrived; `wall_ns` is now in real time, `None` on virtual time
    /// (now is the newest tick). True if a fresh state was delivered.
    fn take(&mut self, wall_ns: Option<u64>) -> Result<bool> {
        let (tick, state) = (&mut self.tick, &mut self.state);
        self.state_in.drain(|s| {
            *tick = s.tick;
            state.offer(s);
        })?;
        let (arm, pc) = (&mut self.arm, &mut self.pc);
        self.arm_in.drain(|a| arm.offer(a))?;
        self.pc_in.drain(|p| pc.offer(p))?;
        let now = wall_ns.unwrap_or(self.tick);
        self.arm.poll(now);
        self.pc.poll(now);
        Ok(self.state.poll(now).is_some())
    }
}

fn main() -> Result<()> {
    let shell = NodeShell::start("base_ctrl")?;
    let span = tracing::info_span!("node", node = "base_ctrl");
    let _g = span.enter();
    let setup = &shell.setup;
    let clock = shell.clock();
    let bus = Bus::open("base_ctrl", &shell.args.prefix)?;
    // Read once per T_b: the queues hold every message of a period T_b.
    let n = u64::from(setup.ratio);
    let mut inputs = BaseInputs {
        state_in: shell.subscriber(&bus, Channel::StateToBase, n)?,
        arm_in: shell.subscriber(&bus, Channel::ArmToBase, n)?,
        pc_in: shell.subscriber(&bus, Channel::PcToBase, n)?,
        state: setup.channel_polled_every(Channel::StateToBase, clock, n),
        arm: setup.channel_polled_every(Channel::ArmToBase, clock, n),
        pc: setup.channel_polled_every(Channel::PcToBase, clock, n),
        tick: 0,
    };
    let out = bus.publisher::<BaseCommand>()?;
    let mut unit = setup.base_unit();
    let stale_periods = u64::from(setup.file.watchdog.base_stale_periods);
    let mut stats = LoopStats::new("base_ctrl")?;
    let mut stale;
    match shell.args.mode {
        Mode::Lockstep => {
            shell.pin_lockstep("base_ctrl");
            // Woken by the arm on update periods only; takes everything that came since.
            stale = Staleness::new("plant/state", stale_periods);
            let wake = bus.listener(Wake::Base)?;
            let next = bus.notifier(Wake::Passivity)?;
            shell.ready("base_ctrl");
            while !shell.stopped() {
                if !wake.wait(POLL)? {
                    continue;
                }
                let t0 = deadline::now_ns();
                let fresh = inputs.take(None)?;
                stale.period(fresh, "base_ctrl");
                let k = inputs.tick;
                if unit.is_update_tick(k)
                    && let Some(s) = inputs.state.held()
                {
                    let a = inputs.arm.held().unwrap_or_default();
                    let p = inputs.pc.held().unwrap_or_default();
                    let mut cmd = unit.step(k, &s, &a, &p);
                    cmd.tick = k;
                    out.send(&cmd)?;
                }
                stats.work(t0, deadline::now_ns());
                next.notify()?;
            }
        }
        Mode::Realtime => {
            launcher::node::realtime_setup("base_ctrl");
            shell.ready("base_ctrl");
            let period = (setup.file.t_b_s * 1e9) as u64;
            let t_m = (setup.file.t_m_s * 1e9) as u64;
            // Its own period is T_b: stale after that many T_b without a fresh state.
            stale = Staleness::new("plant/state", stale_periods);
            let mut next = deadline::aligned_start(period, launcher::node::BASE_PHASE * t_m / 100);
            while !shell.stopped() {
                // Sleep a whole T_b: each subscriber queues what the channel delay needs.
                // Sliced into 100 ms so that a stop request is seen promptly.
                while deadline::now_ns() + 100_000_000 < next && !shell.stopped() {
                    deadline::sleep_until(deadline::now_ns() + 100_000_000);
                }
                deadline::sleep_until(next);
                let woke = deadline::now_ns();
                let fresh = inputs.take(Some(woke))?;
                stale.period(fresh, "base_ctrl");
                if let Some(state) = inputs.state.held() {
                    let a = inputs.arm.held().unwrap_or_default();
                    let p = inputs.pc.held().unwrap_or_default();
                    let mut cmd = unit.update(&state, &a, &p);
                    cmd.tick = inputs.tick;
                    cmd.stamp_ns = deadline::now_ns();
                    out.send(&cmd)?;
                }
                let done = deadline::now_ns();
                stats.cycle(next, woke, done, period);
                let skipped;
                (next, skipped) = deadline::skip_missed(next + period, period, done);
                stats.skip(skipped);
            }
        }
    }
    let channels = [
        (Channel::StateToBase, inputs.state.counts),
        (Channel::ArmToBase, inputs.arm.counts),
        (Channel::PcToBase, inputs.pc.counts),
    ];
    println!(
        "timing {}",
        launcher::node::report(&stats, &channels, &[&stale])
    );
    Ok(())
}
