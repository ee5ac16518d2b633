//! The plant node's loops: integrates the robot every `T_m` under the commands it holds,
//! publishes its state, watches its inputs, and records the run (the same files as
//! `launcher sim`). Lock-step: the schedule's hand-overs ([`PlantHandover`]); real time: its
//! own absolute deadlines at phase 0 of the shared grid.
//!
//! With `--live` the plant also serves the run to Foxglove (`crate::live::node_hook`).

use crate::live::view::LiveView;
use crate::node::{Mode, NodeShell, POLL, Trigger};
use crate::plant_handover::PlantHandover;
use crate::plant_inputs::{PlantInputs, Taken};
use anyhow::{Context, Result, bail};
use messages::PlantState;
use sim::{RunFiles, TickMaker, guard};
use std::time::{Duration, Instant};
use transport::{Bus, LoopStats, Publish, Transport, deadline};

/// A lock-step period that takes longer than this means a peer is gone.
const PEER_TIMEOUT: Duration = Duration::from_secs(5);

/// Everything one plant process owns.
struct PlantLoop<'a, B: Transport> {
    shell: &'a NodeShell,
    bus: &'a B,
    state_out: B::Publisher<PlantState>,
    inputs: PlantInputs<B>,
    files: RunFiles,
    plant: plant::PlantUnit,
    maker: TickMaker<'a>,
    stats: LoopStats,
    /// Periods run.
    k: u64,
    trip: Option<sim::GuardTrip>,
    /// Lock-step `--pace`: waits for each period's wall-clock deadline.
    pacer: Option<crate::pace::Pacer>,
    /// Real time: how late (ms) the loop woke before the catch-up in which the first input
    /// was latched, if it was latched there (`sim::Failure::plant_stall_ms`).
    stall_at_latch: Option<f64>,
    /// `--live`: the WebSocket server on the recording's channels.
    live: Option<LiveView>,
}

/// The plant node's `main`.
pub fn plant_main() -> Result<()> {
    let shell = NodeShell::start("plant")?;
    let span = tracing::info_span!("node", node = "plant");
    let _g = span.enter();
    let bus = Bus::open("plant", &shell.args.prefix)?;
    run_plant(&shell, &bus)
}

/// The plant's loop of `shell`'s mode over transport `bus`, until the run's last period or a
/// stop; then its files and closing lines.
pub fn run_plant<B: Transport>(shell: &NodeShell, bus: &B) -> Result<()> {
    let setup = &shell.setup;
    let (files, live) = crate::live::node_hook::create_files(shell)?;
    let mut p = PlantLoop {
        state_out: bus.publisher::<PlantState>()?,
        inputs: PlantInputs::open(shell, bus)?,
        files,
        plant: setup.plant_unit(),
        maker: TickMaker::new(setup),
        stats: LoopStats::new("plant")?,
        k: 0,
        trip: None,
        pacer: None,
        stall_at_latch: None,
        live,
        bus,
        shell,
    };
    let start = Instant::now();
    let sched = match shell.args.mode {
        Mode::Lockstep => {
            p.lockstep()?;
            None
        }
        Mode::Realtime => Some(p.realtime()?),
    };
    p.finish(start.elapsed().as_secs_f64(), sched)
}

impl<B: Transport> PlantLoop<'_, B> {
    /// The end of a period, the same for both clocks: record it, judge it, and integrate
    /// unless the divergence guard tripped (then the recording ends with the offending
    /// period). True if the run goes on.
    fn close_period(&mut self, state: PlantState, taken: &Taken) -> Result<bool> {
        let robot = &self.inputs.robot;
        let tick = robot.tick(&mut self.maker, &mut self.plant, state, taken);
        self.files.add(&tick)?;
        self.k += 1;
        self.trip = guard(&self.shell.setup, &tick);
        if self.trip.is_none() {
            self.plant.step();
        }
        // Tells the launcher (its progress bar) how far the run is, every
        // `PROGRESS_EVERY` periods: one short line, no per-period I/O.
        if let Some(line) = crate::progress::progress_line(self.k) {
            crate::machine_line::emit(format_args!("{line}"));
        }
        Ok(self.trip.is_none())
    }

    fn running(&self) -> bool {
        self.k < self.shell.setup.ticks() && !self.shell.stopped()
    }

    fn lockstep(&mut self) -> Result<()> {
        self.shell.pin_lockstep("plant");
        let handover = PlantHandover::lockstep(&self.shell.setup, self.bus)?;
        self.shell.ready("plant");
        self.pacer = self.shell.args.pace.map(crate::pace::Pacer::new);
        let t_m = self.shell.setup.t_m_s();
        while self.running() {
            if let Some(p) = &mut self.pacer {
                p.wait_until(self.k as f64 * t_m);
            }
            let state = self.plant.message();
            self.state_out.send(&state)?;
            // The schedule's hand-over: on update periods the chain arm -> base -> observer
            // ends at the observer; otherwise the arm and the observer run side by side and
            // both answer.
            let expect = handover.start_period(self.k)?;
            let asked = Instant::now();
            let mut got = 0;
            while got & expect != expect && !self.shell.stopped() {
                let before = got;
                got |= handover.wait_answers(POLL)?;
                // Nothing for a whole POLL: a dead controller never answers, so its death
                // goes on the record now (not on the hot path of a normal period).
                if got == before {
                    self.inputs.note_supervision(&state, deadline::now_ns())?;
                }
                if asked.elapsed() > PEER_TIMEOUT {
                    bail!(
                        "no answer from the controllers for {PEER_TIMEOUT:?} at tick {}",
                        self.k
                    );
                }
            }
            if self.shell.stopped() {
                break;
            }
            let t0 = deadline::now_ns();
            let taken = self.inputs.take(&state, self.k, &mut self.stats)?;
            if !self.close_period(state, &taken)? {
                break;
            }
            self.stats.work(t0, deadline::now_ns());
        }
        Ok(())
    }

    /// Returns the scheduling the loop ran under (for the timing report).
    fn realtime(&mut self) -> Result<serde_json::Value> {
        let _rt = crate::node::realtime_setup("plant");
        let sched = crate::rt_sched::describe();
        let setup = &self.shell.setup;
        // With `--trigger state` the arm and the observer answer the plant's event.
        let wake = match self.shell.args.trigger {
            Trigger::State => Some(PlantHandover::state_event(setup, self.bus)?),
            Trigger::Deadline => None,
        };
        self.shell.ready("plant");
        let period = (setup.t_m_s() * 1e9) as u64;
        // Period 0 starts on the base controller's grid (a multiple of T_b of the monotonic
        // clock), so that its updates fall on periods 0, n, 2n, ... as in `launcher sim`,
        // not at whatever phase the run happened to start.
        let t_b = (setup.t_b_s() * 1e9) as u64;
        let mut next = deadline::aligned_start(t_b, 0) - period;
        deadline::sleep_until(next);
        while self.running() {
            let mut state = self.plant.message();
            state.stamp_ns = deadline::now_ns();
            self.state_out.send(&state)?;
            if let Some(w) = &wake {
                w.announce_state()?;
            }
            next += period;
            deadline::sleep_until(next);
            let woke = deadline::now_ns();
            // Whatever arrived during the period, through the channel impairments.
            let taken = self.inputs.take(&state, woke, &mut self.stats)?;
            if !self.close_period(state, &taken)? {
                break;
            }
            self.stats.cycle(next, woke, deadline::now_ns(), period);
            if !self.catch_up(&mut next, period)? {
                break;
            }
        }
        Ok(sched)
    }

    /// Woken a whole period or more late (the host or this process stalled): the robot did
    /// not wait. Each period whose window has gone by is integrated under what the plant
    /// holds, through the watchdog (which replaces a command held past its limit by the safe
    /// state), and recorded, but not published: no controller could answer it any more. Then
    /// the loop goes on from the current period, on its grid. False if the guard tripped.
    ///
    /// An input the watchdog latches here went stale while the plant itself published no
    /// state, so no controller could have answered for that part of its silence: the failure
    /// says so, with how late the plant woke (a stall of the plant's host).
    fn catch_up(&mut self, next: &mut u64, period: u64) -> Result<bool> {
        let late_ns = deadline::now_ns().saturating_sub(*next);
        let none_latched = self.inputs.robot.guard.mask() == 0;
        loop {
            let now = deadline::now_ns();
            if self.k >= self.shell.setup.ticks() || now < *next + period {
                return Ok(true);
            }
            *next += period;
            let state = self.plant.message();
            let taken = self.inputs.take(&state, now, &mut self.stats)?;
            let going = self.close_period(state, &taken)?;
            self.stats.skip(1);
            if none_latched && self.stall_at_latch.is_none() && self.inputs.robot.guard.mask() != 0
            {
                self.stall_at_latch = Some(late_ns as f64 / 1e6);
            }
            if !going {
                return Ok(false);
            }
        }
    }

    /// Writes the run's files and the closing `timing` and `done` lines.
    fn finish(mut self, wall: f64, sched: Option<serde_json::Value>) -> Result<()> {
        if let Some(t) = &self.trip {
            tracing::warn!("{t}; recording kept up to that point");
        }
        self.inputs.log_safe_events();
        // How the run ended (`sim::RunEnd`): a signal counts only if it came before the last
        // period.
        let end = sim::RunEnd {
            interrupted: self.shell.interruption(&self.files),
            failure: self
                .inputs
                .robot
                .failure()
                .map(|f| f.during_plant_stall(self.stall_at_latch)),
            trip: self.trip.take(),
        };
        let report = self.inputs.robot.report();
        let pace = self
            .pacer
            .as_ref()
            .map_or(serde_json::Value::Null, crate::pace::Pacer::report);
        // The stream's last periods reach the viewers before the server stops.
        let live =
            crate::live::node_hook::finish_live(self.shell, &mut self.files, self.live.take())?;
        self.files
            .finish(
                &self.shell.setup,
                end,
                wall,
                [("inputs", report), ("pace", pace), ("live", live)],
            )
            .with_context(|| {
                format!("{}: writing the run's files", self.shell.args.out.display())
            })?;
        tracing::info!(ticks = self.k, wall_s = wall, "done");
        let mut timing = self.stats.to_json();
        if let (Some(obj), Some(sched)) = (timing.as_object_mut(), sched) {
            obj.insert("sched".into(), sched);
        }
        crate::machine_line::emit(format_args!("timing {timing}"));
        crate::machine_line::emit(format_args!("done {}", self.k));
        Ok(())
    }
}
