//! The plant node: integrates the robot every `T_m` under the commands it holds, publishes its
//! state, watches its inputs, and records the run (the same files as `launcher sim`).

use anyhow::{Context, Result, bail};
use launcher::node::{Mode, NodeShell, POLL, Trigger};
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState, Supervision};
use plant::{Input, InputGuard};
use scenario::Channel;
use sim::{RunFiles, TickMaker, guard, plant_inputs};
use std::time::{Duration, Instant};
use transport::{
    Bus, ImpairedChannel, LoopStats, PLANT_FROM_ARM, PLANT_FROM_PASSIVITY, Subscriber, Wake,
    deadline,
};

/// A lock-step period that takes longer than this means a peer is gone.
const PEER_TIMEOUT: Duration = Duration::from_secs(5);

/// The plant's input side: the three command channels, the supervisor's word and the watchdog.
struct Inputs {
    arm_in: Subscriber<ArmCommand>,
    base_in: Subscriber<BaseCommand>,
    pc_in: Subscriber<PcCommand>,
    supervision: Subscriber<Supervision>,
    arm: ImpairedChannel<ArmCommand>,
    base: ImpairedChannel<BaseCommand>,
    pc: ImpairedChannel<PcCommand>,
    guard: InputGuard,
    /// The controllers' latest outputs as published (what the recording shows).
    raw: (ArmCommand, BaseCommand, PcCommand),
}

impl Inputs {
    /// Everything that arrived for the period of `state`, at channel time `now`; gives the plant
    /// its commands (held or safe) and returns the controllers' outputs for the recording.
    fn take(
        &mut self,
        plant: &mut plant::PlantUnit,
        state: &PlantState,
        now: u64,
        stats: &mut LoopStats,
    ) -> Result<sim::HeldInputs> {
        let (arm, base, pc) = (&mut self.arm, &mut self.base, &mut self.pc);
        let raw = &mut self.raw;
        self.arm_in.drain(|a| {
            if a.state_stamp_ns > 0 && a.stamp_ns >= a.state_stamp_ns {
                stats.latency(a.stamp_ns - a.state_stamp_ns);
            }
            raw.0 = a;
            arm.offer(a);
        })?;
        self.base_in.drain(|b| {
            raw.1 = b;
            base.offer(b);
        })?;
        self.pc_in.drain(|p| {
            raw.2 = p;
            pc.offer(p);
        })?;
        let stamp = deadline::now_ns();
        if let Some(s) = self.supervision.latest()? {
            for (bit, input) in [
                (Supervision::ARM, Input::Arm),
                (Supervision::BASE, Input::Base),
                (Supervision::PASSIVITY, Input::Passivity),
            ] {
                if s.dead & bit != 0 {
                    self.guard.dead(input, state, stamp);
                }
            }
        }
        let held = plant_inputs(
            now,
            state.tick,
            &mut self.guard,
            &mut self.arm,
            &mut self.base,
            &mut self.pc,
        );
        self.guard.check(state, stamp);
        self.guard.apply(plant, state, held);
        Ok(held)
    }
}

/// The end of a period, the same for both clocks: record it, judge it, and integrate unless
/// the divergence guard tripped (then the recording ends with the offending period).
fn close_period(
    setup: &scenario::Setup,
    plant: &mut plant::PlantUnit,
    maker: &mut TickMaker,
    files: &mut RunFiles,
    state: PlantState,
    inputs: &Inputs,
    held: sim::HeldInputs,
) -> Result<Option<sim::GuardTrip>> {
    let (arm, base, pc) = inputs.raw;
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

fn main() -> Result<()> {
    let shell = NodeShell::start("plant")?;
    let span = tracing::info_span!("node", node = "plant");
    let _g = span.enter();
    let setup = &shell.setup;
    let clock = shell.clock();
    let bus = Bus::open("plant", &shell.args.prefix)?;
    let state_out = bus.publisher::<PlantState>()?;
    let mut inputs = Inputs {
        arm_in: shell.subscriber(&bus, Channel::ArmToPlant, 1)?,
        base_in: shell.subscriber(&bus, Channel::BaseToPlant, 1)?,
        pc_in: shell.subscriber(&bus, Channel::PcToPlant, 1)?,
        supervision: bus.subscriber()?,
        arm: setup.channel(Channel::ArmToPlant, clock),
        base: setup.channel(Channel::BaseToPlant, clock),
        pc: setup.channel(Channel::PcToPlant, clock),
        guard: setup.input_guard(),
        raw: Default::default(),
    };
    let mut files = RunFiles::create(&shell.args.out, setup)?;
    let mut plant = setup.plant_unit();
    let mut maker = TickMaker::new(setup);
    let mut trip = None;
    let mut stats = LoopStats::new("plant")?;
    let start = Instant::now();
    let mut k = 0;
    match shell.args.mode {
        Mode::Lockstep => {
            let arm_wake = bus.notifier(Wake::Arm)?;
            let pc_wake = bus.notifier(Wake::Passivity)?;
            let wake = bus.listener(Wake::Plant)?;
            let (from_arm, from_pc) = (1u64 << PLANT_FROM_ARM, 1u64 << PLANT_FROM_PASSIVITY);
            shell.ready("plant");
            while k < setup.ticks && !shell.stopped() {
                let state = plant.message();
                state_out.send(&state)?;
                // Update period: the chain arm -> base -> observer ends at the observer.
                // Otherwise the arm and the observer run side by side and both answer.
                let expect = if k % u64::from(setup.ratio) == 0 {
                    arm_wake.notify()?;
                    from_pc
                } else {
                    arm_wake.notify()?;
                    pc_wake.notify()?;
                    from_arm | from_pc
                };
                let asked = Instant::now();
                let mut got = 0;
                while got & expect != expect && !shell.stopped() {
                    got |= wake.wait_ids(POLL)?;
                    if asked.elapsed() > PEER_TIMEOUT {
                        bail!("no answer from the controllers for {PEER_TIMEOUT:?} at tick {k}");
                    }
                }
                if shell.stopped() {
                    break;
                }
                let t0 = deadline::now_ns();
                let held = inputs.take(&mut plant, &state, k, &mut stats)?;
                k += 1;
                trip = close_period(
                    setup, &mut plant, &mut maker, &mut files, state, &inputs, held,
                )?;
                if trip.is_some() {
                    break;
                }
                stats.work(t0, deadline::now_ns());
            }
        }
        Mode::Realtime => {
            launcher::node::realtime_setup("plant");
            // With `--trigger state` the arm and the observer answer the plant's event.
            let wake = match shell.args.trigger {
                Trigger::State => Some((bus.notifier(Wake::Arm)?, bus.notifier(Wake::Passivity)?)),
                Trigger::Deadline => None,
            };
            shell.ready("plant");
            let period = (setup.file.t_m_s * 1e9) as u64;
            let mut next = deadline::aligned_start(period, 0) - period;
            deadline::sleep_until(next);
            while k < setup.ticks && !shell.stopped() {
                let mut state = plant.message();
                state.stamp_ns = deadline::now_ns();
                state_out.send(&state)?;
                if let Some((arm, pc)) = &wake {
                    arm.notify()?;
                    pc.notify()?;
                }
                next += period;
                deadline::sleep_until(next);
                let woke = deadline::now_ns();
                // Whatever arrived during the period, through the channel impairments.
                let held = inputs.take(&mut plant, &state, woke, &mut stats)?;
                k += 1;
                trip = close_period(
                    setup, &mut plant, &mut maker, &mut files, state, &inputs, held,
                )?;
                if trip.is_some() {
                    break;
                }
                stats.cycle(next, woke, deadline::now_ns(), period);
            }
        }
    }
    if let Some(t) = &trip {
        tracing::warn!("{t}; recording kept up to that point");
    }
    for e in inputs.guard.events() {
        tracing::warn!(input = ?e.input, reason = ?e.reason, t_s = e.t_s, "input in the safe state");
    }
    let wall = start.elapsed().as_secs_f64();
    let channels = [
        (Channel::ArmToPlant.name(), inputs.arm.counts),
        (Channel::BaseToPlant.name(), inputs.base.counts),
        (Channel::PcToPlant.name(), inputs.pc.counts),
    ];
    files
        .finish(
            setup,
            trip,
            wall,
            Some((
                "inputs",
                sim::inputs_report(inputs.guard.events(), &channels),
            )),
        )
        .with_context(|| format!("{}: writing the run's files", shell.args.out.display()))?;
    tracing::info!(ticks = k, wall_s = wall, "done");
    println!("timing {}", stats.to_json());
    println!("done {k}");
    Ok(())
}
