//! The passivity observer and controller node, every `T_m` (eqs. 19-21).

use anyhow::Result;
use launcher::node::{Mode, NodeShell, POLL};
use messages::{BaseCommand, PcCommand, PlantState};
use sim::DelayLine;
use transport::{Bus, LoopStats, Wake, deadline};

fn main() -> Result<()> {
    let shell = NodeShell::start("passivity")?;
    let span = tracing::info_span!("node", node = "passivity");
    let _g = span.enter();
    let setup = &shell.setup;
    let d = setup.file.delays;
    let bus = Bus::open("passivity", &shell.args.prefix)?;
    let state_in = bus.subscriber::<PlantState>()?;
    let base_in = bus.subscriber::<BaseCommand>()?;
    let out = bus.publisher::<PcCommand>()?;
    let mut unit = setup.passivity_unit();
    let mut cmd = PcCommand::default();
    let mut stats = LoopStats::new("passivity")?;
    let mut warned = false;
    let mut step = |s: &PlantState, b: &BaseCommand, cmd: &mut PcCommand| match unit.step(s, b) {
        Ok(c) => *cmd = c,
        Err(e) if !warned => {
            warned = true;
            tracing::error!("{e}; holding the last command");
        }
        Err(_) => {}
    };
    match shell.args.mode {
        Mode::Lockstep => {
            let (mut state_line, mut base_line) = (
                DelayLine::new(d.state_to_passivity),
                DelayLine::new(d.base_to_passivity),
            );
            let wake = bus.listener(Wake::Passivity)?;
            let next = bus.notifier(Wake::Plant)?;
            shell.ready("passivity");
            while !shell.stopped() {
                if !wake.wait(POLL)? {
                    continue;
                }
                let t0 = deadline::now_ns();
                if let Some(s) = state_in.latest()? {
                    state_line.push(s);
                }
                if let Some(b) = base_in.latest()? {
                    base_line.push(b);
                }
                if let Some(s) = state_line.get() {
                    step(&s, &base_line.get().unwrap_or_default(), &mut cmd);
                }
                out.send(&cmd)?;
                stats.work(t0, deadline::now_ns());
                next.notify()?;
            }
        }
        Mode::Realtime => {
            launcher::node::realtime_setup("passivity");
            shell.ready("passivity");
            let period = (setup.file.t_m_s * 1e9) as u64;
            let mut next =
                deadline::aligned_start(period, launcher::node::PASSIVITY_PHASE * period / 100);
            let mut base = BaseCommand::default();
            while !shell.stopped() {
                deadline::sleep_until(next);
                let woke = deadline::now_ns();
                if let Some(b) = base_in.latest()? {
                    base = b;
                }
                if let Some(s) = state_in.latest()? {
                    step(&s, &base, &mut cmd);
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
