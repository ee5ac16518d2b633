//! The base controller node: every `T_b`, the base wrench of eq. (16), held by its receivers.

use anyhow::Result;
use launcher::node::{Mode, NodeShell, POLL};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use sim::DelayLine;
use transport::{Bus, Wake, deadline};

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
                next.notify()?;
            }
        }
        Mode::Realtime => {
            deadline::tighten_timer_slack();
            shell.ready("base_ctrl");
            let period = (setup.file.t_b_s * 1e9) as u64;
            let mut next = deadline::now_ns();
            let (mut s, mut a, mut p) = (None, ArmCommand::default(), PcCommand::default());
            while !shell.stopped() {
                // Wake every T_m to keep the latest inputs, compute every T_b.
                deadline::sleep_until(
                    next.min(deadline::now_ns() + (setup.file.t_m_s * 1e9) as u64),
                );
                if let Some(x) = state_in.latest()? {
                    s = Some(x);
                }
                if let Some(x) = arm_in.latest()? {
                    a = x;
                }
                if let Some(x) = pc_in.latest()? {
                    p = x;
                }
                if deadline::now_ns() >= next
                    && let Some(state) = s
                {
                    cmd = unit.update(&state, &a, &p);
                    cmd.stamp_ns = deadline::now_ns();
                    out.send(&cmd)?;
                    next += period;
                }
            }
        }
    }
    Ok(())
}
