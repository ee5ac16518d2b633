//! The base controller node: every `T_b`, the base wrench of eq. (16), held by its receivers.

use anyhow::Result;
use launcher::node::{Mode, NodeShell, POLL};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use sim::DelayLine;
use transport::{Bus, LoopStats, Wake, deadline};

fn main() -> Result<()> {
    let shell = NodeShell::start("base_ctrl")?;
    let span = tracing::info_span!("node", node = "base_ctrl");
    let _g = span.enter();
    let setup = &shell.setup;
    let d = setup.file.delays;
    let bus = Bus::open("base_ctrl", &shell.args.prefix)?;
    let state_in = bus.subscriber::<PlantState>()?;
    let arm_in = bus.subscriber::<ArmCommand>()?;
    let pc_in = bus.subscriber::<PcCommand>()?;
    let out = bus.publisher::<BaseCommand>()?;
    let mut unit = setup.base_unit();
    let mut cmd = BaseCommand::default();
    let mut stats = LoopStats::new("base_ctrl")?;
    match shell.args.mode {
        Mode::Lockstep => {
            let (mut state_line, mut arm_line, mut pc_line) = (
                DelayLine::new(d.state_to_base),
                DelayLine::new(d.arm_to_base),
                DelayLine::new(d.pc_to_base),
            );
            let wake = bus.listener(Wake::Base)?;
            let next = bus.notifier(Wake::Passivity)?;
            shell.ready("base_ctrl");
            while !shell.stopped() {
                if !wake.wait(POLL)? {
                    continue;
                }
                let t0 = deadline::now_ns();
                let Some(now) = state_in.latest()? else {
                    continue;
                };
                state_line.push(now);
                if let Some(a) = arm_in.latest()? {
                    arm_line.push(a);
                }
                if let Some(p) = pc_in.latest()? {
                    pc_line.push(p);
                }
                if unit.is_update_tick(now.tick)
                    && let Some(s) = state_line.get()
                {
                    let a = arm_line.get().unwrap_or_default();
                    let p = pc_line.get().unwrap_or_default();
                    cmd = unit.step(now.tick, &s, &a, &p);
                }
                out.send(&cmd)?;
                stats.work(t0, deadline::now_ns());
                next.notify()?;
            }
        }
        Mode::Realtime => {
            launcher::node::realtime_setup("base_ctrl");
            shell.ready("base_ctrl");
            let period = (setup.file.t_b_s * 1e9) as u64;
            let t_m = (setup.file.t_m_s * 1e9) as u64;
            let mut next = deadline::aligned_start(period, launcher::node::BASE_PHASE * t_m / 100);
            let (mut a, mut p) = (ArmCommand::default(), PcCommand::default());
            while !shell.stopped() {
                // Sleep a whole T_b: each subscriber keeps only its newest sample meanwhile.
                // Sliced into 100 ms so that a stop request is seen promptly.
                while deadline::now_ns() + 100_000_000 < next && !shell.stopped() {
                    deadline::sleep_until(deadline::now_ns() + 100_000_000);
                }
                deadline::sleep_until(next);
                let woke = deadline::now_ns();
                if let Some(x) = arm_in.latest()? {
                    a = x;
                }
                if let Some(x) = pc_in.latest()? {
                    p = x;
                }
                if let Some(state) = state_in.latest()? {
                    cmd = unit.update(&state, &a, &p);
                    cmd.stamp_ns = deadline::now_ns();
                    out.send(&cmd)?;
                }
                stats.cycle(next, woke, deadline::now_ns(), period);
                next += period;
            }
        }
    }
    println!("timing {}", stats.to_json());
    Ok(())
}
