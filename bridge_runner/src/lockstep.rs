//! The bridge in lock-step: the plant node's schedule with the plant on the far side of the
//! wire, the hardware (the emulator) stepping once per command. The recording is then
//! `launcher sim`'s, byte for byte.

use crate::bridge_node::{Bridge, Ending, PEER_TIMEOUT};
use anyhow::{Result, bail};
use bridge::wire;
use runtime::node::POLL;
use runtime::plant_handover::PlantHandover;
use std::time::Instant;
use transport::{Publish, Transport, deadline};

impl<B: Transport> Bridge<'_, B> {
    /// Lock-step: the plant node's schedule with the plant on the far side of the wire.
    pub(crate) fn lockstep(&mut self, first: wire::StateMsg) -> Result<Ending> {
        self.shell.pin_lockstep("bridge");
        let setup = self.setup;
        let handover = PlantHandover::lockstep(setup, &self.bus)?;
        let mut state = first.to_plant();
        loop {
            if self.shell.stopped() {
                return Ok(Ending::Interrupted);
            }
            state.stamp_ns = deadline::now_ns();
            self.state_out.send(&state)?;
            // As the plant node: the schedule's hand-over for this period.
            let expect = handover.start_period(state.tick)?;
            let asked = Instant::now();
            let mut got = 0;
            while got & expect != expect {
                got |= handover.wait_answers(POLL)?;
                if self.shell.stopped() {
                    return Ok(Ending::Interrupted);
                }
                if asked.elapsed() > PEER_TIMEOUT {
                    bail!(
                        "no answer from the controllers for {PEER_TIMEOUT:?} at tick {}",
                        state.tick
                    );
                }
            }
            let t0 = deadline::now_ns();
            let taken = self.inputs.take(&state, state.tick, &mut self.stats)?;
            let done = self.rec.record(state, &self.inputs, &taken)?;
            self.send_command(&taken, &state.dq, deadline::now_ns());
            self.stats.work(t0, deadline::now_ns());
            if done {
                return Ok(self.finished());
            }
            // The hardware's answer: the next state (a repeat of this one is ignored).
            let asked = Instant::now();
            state = loop {
                self.link.wait_readable(POLL.as_nanos() as u64);
                if let Some(s) = self
                    .link
                    .recv_newest(deadline::now_ns())
                    .and_then(Self::state_of)
                    && s.tick == state.tick + 1
                {
                    self.last_tick = s.tick;
                    break s.to_plant();
                }
                if self.shell.stopped() {
                    return Ok(Ending::Interrupted);
                }
                if asked.elapsed() > PEER_TIMEOUT {
                    bail!(
                        "the robot at {} sent no valid state for {PEER_TIMEOUT:?} (recording kept up to tick {})",
                        self.cfg.hardware_addr,
                        state.tick
                    );
                }
            };
        }
    }
}
