//! The plant node: integrates the robot every `T_m` under the commands it holds, publishes its
//! state, and records the run (the same files as `launcher sim`).

use anyhow::{Context, Result, bail};
use launcher::node::{Mode, NodeShell, POLL};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use sim::{DelayLine, RunFiles, TickMaker, guard};
use std::time::{Duration, Instant};
use transport::{Bus, LoopStats, Wake, deadline};

/// A lock-step period that takes longer than this means a peer is gone.
const PEER_TIMEOUT: Duration = Duration::from_secs(5);

/// The end of a period, the same for both clocks: record it, judge it, and integrate unless
/// the divergence guard tripped (then the recording ends with the offending period).
fn close_period(
    setup: &scenario::Setup,
    plant: &mut plant::PlantUnit,
    maker: &mut TickMaker,
    files: &mut RunFiles,
    state: PlantState,
    (arm, base, pc): (ArmCommand, BaseCommand, PcCommand),
) -> Result<Option<sim::GuardTrip>> {
    let tick = maker.make(plant, state, arm, base, pc);
    files.add(&tick)?;
    let trip = guard(setup, &tick);
    if trip.is_none() {
        plant.step();
    }
    Ok(trip)
}

/// Tells the launcher (its progress bar) how far the run is, every
/// [`launcher::progress::PROGRESS_EVERY`] periods: one short line, no per-period I/O.
fn report_progress(k: u64) {
    if let Some(line) = launcher::progress::progress_line(k) {
        println!("{line}");
    }
}

fn main() -> Result<()> {
    let shell = NodeShell::start("plant")?;
    let span = tracing::info_span!("node", node = "plant");
    let _g = span.enter();
    let setup = &shell.setup;
    let d = setup.file.delays;
    let bus = Bus::open("plant", &shell.args.prefix)?;
    let state_out = bus.publisher::<PlantState>()?;
    let arm_in = bus.subscriber::<ArmCommand>()?;
    let base_in = bus.subscriber::<BaseCommand>()?;
    let pc_in = bus.subscriber::<PcCommand>()?;
    let mut files = RunFiles::create(&shell.args.out, setup)?;
    let mut plant = setup.plant_unit();
    let mut maker = TickMaker::new(setup);
    let (mut arm, mut base, mut pc) = (
        ArmCommand::default(),
        BaseCommand::default(),
        PcCommand::default(),
    );
    let mut trip = None;
    let mut stats = LoopStats::new("plant")?;
    let start = Instant::now();
    let mut k = 0;
    match shell.args.mode {
        Mode::Lockstep => {
            let first = bus.notifier(Wake::Arm)?;
            let wake = bus.listener(Wake::Plant)?;
            let (mut arm_line, mut base_line, mut pc_line) = (
                DelayLine::new(d.arm_to_plant),
                DelayLine::new(d.base_to_plant),
                DelayLine::new(d.pc_to_plant),
            );
            shell.ready("plant");
            while k < setup.ticks && !shell.stopped() {
                let mut state = plant.message();
                state.stamp_ns = deadline::now_ns();
                state_out.send(&state)?;
                first.notify()?;
                let asked = Instant::now();
                loop {
                    if wake.wait(POLL)? {
                        break;
                    }
                    if shell.stopped() {
                        break;
                    }
                    if asked.elapsed() > PEER_TIMEOUT {
                        bail!("no answer from the controllers for {PEER_TIMEOUT:?} at tick {k}");
                    }
                }
                if shell.stopped() {
                    break;
                }
                let t0 = deadline::now_ns();
                // Each peer published exactly once this period.
                arm = arm_in.latest()?.unwrap_or(arm);
                base = base_in.latest()?.unwrap_or(base);
                pc = pc_in.latest()?.unwrap_or(pc);
                arm_line.push(arm);
                base_line.push(base);
                pc_line.push(pc);
                plant.set_arm(&arm_line.get().unwrap_or_default());
                plant.set_base(&base_line.get().unwrap_or_default());
                plant.set_pc(&pc_line.get().unwrap_or_default());
                k += 1;
                trip = close_period(
                    setup,
                    &mut plant,
                    &mut maker,
                    &mut files,
                    state,
                    (arm, base, pc),
                )?;
                if trip.is_some() {
                    break;
                }
                stats.work(t0, deadline::now_ns());
                report_progress(k);
            }
        }
        Mode::Realtime => {
            launcher::node::realtime_setup("plant");
            shell.ready("plant");
            let period = (setup.file.t_m_s * 1e9) as u64;
            let mut next = deadline::aligned_start(period, 0) - period;
            deadline::sleep_until(next);
            while k < setup.ticks && !shell.stopped() {
                let mut state = plant.message();
                state.stamp_ns = deadline::now_ns();
                state_out.send(&state)?;
                next += period;
                deadline::sleep_until(next);
                let woke = deadline::now_ns();
                // Whatever arrived during the period: the latest of each, else the held one.
                if let Some(a) = arm_in.latest()? {
                    if a.state_stamp_ns > 0 && a.stamp_ns >= a.state_stamp_ns {
                        stats.latency(a.stamp_ns - a.state_stamp_ns);
                    }
                    arm = a;
                }
                base = base_in.latest()?.unwrap_or(base);
                pc = pc_in.latest()?.unwrap_or(pc);
                plant.set_arm(&arm);
                plant.set_base(&base);
                plant.set_pc(&pc);
                k += 1;
                trip = close_period(
                    setup,
                    &mut plant,
                    &mut maker,
                    &mut files,
                    state,
                    (arm, base, pc),
                )?;
                if trip.is_some() {
                    break;
                }
                stats.cycle(next, woke, deadline::now_ns(), period);
                report_progress(k);
            }
        }
    }
    if let Some(t) = &trip {
        tracing::warn!("{t}; recording kept up to that point");
    }
    let wall = start.elapsed().as_secs_f64();
    files
        .finish(setup, trip, wall, None)
        .with_context(|| format!("{}: writing the run's files", shell.args.out.display()))?;
    tracing::info!(ticks = k, wall_s = wall, "done");
    println!("timing {}", stats.to_json());
    println!("done {k}");
    Ok(())
}
