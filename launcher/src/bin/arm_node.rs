//! The arm controller node: plant state in, joint torques out, every `T_m` (eqs. 2, 7, 15).

use anyhow::Result;
use launcher::node::{Mode, NodeShell, POLL};
use messages::{ArmCommand, PlantState};
use sim::DelayLine;
use transport::{Bus, LoopStats, Wake, deadline};

fn main() -> Result<()> {
    let shell = NodeShell::start("arm_ctrl")?;
    let span = tracing::info_span!("node", node = "arm_ctrl");
    let _g = span.enter();
    let setup = &shell.setup;
    let bus = Bus::open("arm_ctrl", &shell.args.prefix)?;
    let state_in = bus.subscriber::<PlantState>()?;
    let out = bus.publisher::<ArmCommand>()?;
    let mut unit = setup.arm_unit();
    let mut state_line = DelayLine::new(setup.file.delays.state_to_arm);
    let mut cmd = ArmCommand::default();
    let mut stats = LoopStats::new("arm_ctrl")?;
    match shell.args.mode {
        Mode::Lockstep => {
            let wake = bus.listener(Wake::Arm)?;
            let next = bus.notifier(Wake::Base)?;
            shell.ready("arm_ctrl");
            while !shell.stopped() {
                if !wake.wait(POLL)? {
                    continue;
                }
                let t0 = deadline::now_ns();
                if let Some(s) = state_in.latest()? {
                    state_line.push(s);
                }
                if let Some(s) = state_line.get() {
                    cmd = unit.step(&s);
                }
                out.send(&cmd)?;
                stats.work(t0, deadline::now_ns());
                next.notify()?;
            }
        }
        Mode::Realtime => {
            launcher::node::realtime_setup("arm_ctrl");
            shell.ready("arm_ctrl");
            let period = (setup.file.t_m_s * 1e9) as u64;
            let mut next =
                deadline::aligned_start(period, launcher::node::ARM_PHASE * period / 100);
            while !shell.stopped() {
                deadline::sleep_until(next);
                let woke = deadline::now_ns();
                if let Some(s) = state_in.latest()? {
                    cmd = unit.step(&s);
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
