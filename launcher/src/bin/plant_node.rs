//! The plant node: integrates the robot every `T_m` under the commands it holds, publishes its
//! state, watches its inputs, and records the run (the same files as `launcher sim`).

use anyhow::{Context, Result, bail};
use launcher::node::{Mode, NodeShell, POLL, Trigger};
use launcher::plant_handover::PlantHandover;
use launcher::plant_inputs::{PlantInputs, Taken};
use messages::PlantState;
use sim::{RunFiles, TickMaker, guard};
use std::time::{Duration, Instant};
use transport::{Bus, LoopStats, deadline};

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
    inputs: &PlantInputs,
    taken: &Taken,
) -> Result<Option<sim::GuardTrip>> {
    let (arm, base, pc) = inputs.raw;
    let (a, b, p) = taken.commands;
    plant.set_arm(&a);
    plant.set_base(&b);
    plant.set_pc(&p);
    let held = taken.held;
    let tick = maker
        .make(plant, state, arm, base, pc)
        .with_inputs(&inputs.guard, held);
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
    let bus = Bus::open("plant", &shell.args.prefix)?;
    let state_out = bus.publisher::<PlantState>()?;
    let mut inputs = PlantInputs::open(&shell, &bus)?;
    let mut files = RunFiles::create(&shell.args.out, setup)?;
    let mut plant = setup.plant_unit();
    let mut maker = TickMaker::new(setup);
    let mut trip = None;
    let mut stats = LoopStats::new("plant")?;
    let start = Instant::now();
    let mut k = 0;
    let mut sched = None;
    match shell.args.mode {
        Mode::Lockstep => {
            shell.pin_lockstep("plant");
            let handover = PlantHandover::lockstep(setup, &bus)?;
            shell.ready("plant");
            while k < setup.ticks && !shell.stopped() {
                let state = plant.message();
                state_out.send(&state)?;
                // The schedule's hand-over: on update periods the chain arm -> base ->
                // observer ends at the observer; otherwise the arm and the observer run side
                // by side and both answer.
                let expect = handover.start_period(k)?;
                let asked = Instant::now();
                let mut got = 0;
                while got & expect != expect && !shell.stopped() {
                    let before = got;
                    got |= handover.wait_answers(POLL)?;
                    // Nothing for a whole POLL: a dead controller never answers, so its
                    // death goes on the record now (not on the hot path of a normal period).
                    if got == before {
                        inputs.note_supervision(&state, deadline::now_ns())?;
                    }
                    if asked.elapsed() > PEER_TIMEOUT {
                        bail!("no answer from the controllers for {PEER_TIMEOUT:?} at tick {k}");
                    }
                }
                if shell.stopped() {
                    break;
                }
                let t0 = deadline::now_ns();
                let taken = inputs.take(&state, k, &mut stats)?;
                k += 1;
                trip = close_period(
                    setup, &mut plant, &mut maker, &mut files, state, &inputs, &taken,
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
            sched = Some(launcher::rt_sched::describe());
            // With `--trigger state` the arm and the observer answer the plant's event.
            let wake = match shell.args.trigger {
                Trigger::State => Some(PlantHandover::state_event(setup, &bus)?),
                Trigger::Deadline => None,
            };
            shell.ready("plant");
            let period = (setup.file.t_m_s * 1e9) as u64;
            // Period 0 starts on the base controller's grid (a multiple of T_b of the
            // monotonic clock), so that its updates fall on periods 0, n, 2n, ... as in
            // `launcher sim`, not at whatever phase the run happened to start.
            let t_b = (setup.file.t_b_s * 1e9) as u64;
            let mut next = deadline::aligned_start(t_b, 0) - period;
            deadline::sleep_until(next);
            while k < setup.ticks && !shell.stopped() {
                let mut state = plant.message();
                state.stamp_ns = deadline::now_ns();
                state_out.send(&state)?;
                if let Some(w) = &wake {
                    w.announce_state()?;
                }
                next += period;
                deadline::sleep_until(next);
                let woke = deadline::now_ns();
                // Whatever arrived during the period, through the channel impairments.
                let taken = inputs.take(&state, woke, &mut stats)?;
                k += 1;
                trip = close_period(
                    setup, &mut plant, &mut maker, &mut files, state, &inputs, &taken,
                )?;
                if trip.is_some() {
                    break;
                }
                stats.cycle(next, woke, deadline::now_ns(), period);
                report_progress(k);
                // Woken a whole period or more late (the host or this process stalled): the
                // robot did not wait. Each period whose window has gone by is integrated under
                // what the plant holds, through the watchdog (which replaces a command held
                // past its limit by the safe state), and recorded, but not published: no
                // controller could answer it any more. Then the loop goes on from the current
                // period, on its grid.
                loop {
                    let now = deadline::now_ns();
                    if k >= setup.ticks || now < next + period {
                        break;
                    }
                    next += period;
                    let state = plant.message();
                    let taken = inputs.take(&state, now, &mut stats)?;
                    k += 1;
                    trip = close_period(
                        setup, &mut plant, &mut maker, &mut files, state, &inputs, &taken,
                    )?;
                    stats.skip(1);
                    report_progress(k);
                    if trip.is_some() {
                        break;
                    }
                }
                if trip.is_some() {
                    break;
                }
            }
        }
    }
    if let Some(t) = &trip {
        tracing::warn!("{t}; recording kept up to that point");
    }
    inputs.log_safe_events();
    let wall = start.elapsed().as_secs_f64();
    // How the run ended (`sim::RunEnd`): a signal counts only if it came before the last period.
    let end = sim::RunEnd {
        interrupted: shell.interruption(&files),
        failure: inputs.failure(),
        trip,
    };
    files
        .finish(setup, end, wall, Some(("inputs", inputs.report())))
        .with_context(|| format!("{}: writing the run's files", shell.args.out.display()))?;
    tracing::info!(ticks = k, wall_s = wall, "done");
    let mut timing = stats.to_json();
    if let (Some(obj), Some(sched)) = (timing.as_object_mut(), sched) {
        obj.insert("sched".into(), sched);
    }
    println!("timing {timing}");
    println!("done {k}");
    Ok(())
}
