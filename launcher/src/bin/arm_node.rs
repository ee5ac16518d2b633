//! The arm controller node: plant state in, joint torques out, every `T_m` (eqs. 2, 7, 15).

use anyhow::Result;
use launcher::node::{Mode, NodeShell, POLL};
use messages::{ArmCommand, PlantState};
use sim::DelayLine;
use transport::{Bus, Wake, deadline};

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
    match shell.args.mode {
        Mode::Lockstep => {
            let wake = bus.listener(Wake::Arm)?;
            let next = bus.notifier(Wake::Base)?;
            shell.ready("arm_ctrl");
            while !shell.stopped() {
                if !wake.wait(POLL)? {
                    continue;
                }
                if let Some(s) = state_in.latest()? {
                    state_line.push(s);
                }
                if let Some(s) = state_line.get() {
                    cmd = unit.step(&s);
                }
                out.send(&cmd)?;
                next.notify()?;
            }
        }
        Mode::Realtime => {
            deadline::tighten_timer_slack();
            shell.ready("arm_ctrl");
            let period = (setup.file.t_m_s * 1e9) as u64;
            let mut next = deadline::now_ns() + period;
            while !shell.stopped() {
                deadline::sleep_until(next);
                next += period;
                if let Some(s) = state_in.latest()? {
                    cmd = unit.step(&s);
                    cmd.stamp_ns = deadline::now_ns();
                    out.send(&cmd)?;
                }
            }
        }
    }
    Ok(())
}
