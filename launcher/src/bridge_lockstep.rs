//! The bridge in lock-step: the plant node's schedule with the plant on the far side of the
//! wire, the hardware (the emulator) stepping once per command. The recording is then
//! `launcher sim`'s, byte for byte.

use crate::bridge_runner::{Bridge, Ending, PEER_TIMEOUT};
use crate::node::POLL;
use crate::plant_handover::PlantHandover;
use anyhow::{Result, bail};
use bridge::wire;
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

#[cfg(test)]
mod tests {
    use crate::test_nodes::{controllers, shell, sim_recording};
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{Arc, Barrier};
    use transport::MemoryBus;

    /// The recording without the true port work, which only a plant that integrates the robot
    /// knows (through the bridge it is "not measured", NaN); the number of rows of it.
    fn without_true_work(csv: &[u8]) -> (String, usize) {
        let text = String::from_utf8_lossy(csv);
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
        let keep: Vec<bool> = header.iter().map(|h| !h.starts_with("e_true_")).collect();
        let mut out = String::new();
        let mut rows = 0;
        for line in std::iter::once(header.join(",")).chain(lines.map(str::to_string)) {
            let kept: Vec<&str> = line
                .split(',')
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(f, _)| f)
                .collect();
            out.push_str(&kept.join(","));
            out.push('\n');
            rows += 1;
        }
        (out, rows)
    }

    /// The bridge's lock-step loop, the emulated robot's over real UDP sockets on the loopback,
    /// and the three controllers, as threads of this process (the controllers and the bridge
    /// over the in-process transport): the bridge's recording is `launcher sim`'s, byte for
    /// byte but for the true port work. The process test (`tests/bridge.rs`) shows the
    /// same with iceoryx2 and five processes.
    #[test]
    fn bridge_emulator_and_controllers_as_threads_record_what_launcher_sim_records() {
        let dir = std::env::temp_dir().join(format!("bridge_lockstep_{}", std::process::id()));
        let (sim_out, run_out) = (dir.join("sim"), dir.join("run"));
        let (stop, robot_stop) = (
            Arc::new(AtomicBool::new(false)),
            Arc::new(AtomicBool::new(false)),
        );
        // Two free loopback ports (bound and released; the race with another process for the
        // same port in between is the only way this test could fail for the host's sake).
        let free = || {
            std::net::UdpSocket::bind("127.0.0.1:0")
                .and_then(|s| s.local_addr())
                .unwrap()
        };
        let (bridge_addr, hardware_addr) = (free(), free());
        let a = sim_recording(&shell(&sim_out, &stop, &[], 1.2), &sim_out);
        let robot = {
            let s = shell(&run_out, &robot_stop, &[], 1.2);
            let cfg = bridge::BridgeConfig {
                bridge_addr,
                hardware_addr,
                ..*s.setup.bridge()
            };
            std::thread::spawn(move || {
                let t_m_s = s.setup.t_m_s();
                let mut link = crate::emulator_runner::robot_link(&cfg, t_m_s, true).unwrap();
                let mut emu = crate::emulator_runner::robot(&s.setup);
                crate::emulator_lockstep::lockstep_loop(&s, &mut link, &mut emu).unwrap();
            })
        };
        let bus = MemoryBus::new();
        let start = Arc::new(Barrier::new(4));
        let nodes = controllers(|| shell(&run_out, &stop, &[], 1.2), &bus, &start);
        start.wait();
        let b = shell(&run_out, &stop, &[], 1.2);
        let cfg = bridge::BridgeConfig {
            bridge_addr,
            hardware_addr,
            ..*b.setup.bridge()
        };
        crate::bridge_runner::run_bridge(&b, cfg, bus).unwrap();
        stop.store(true, Ordering::Relaxed);
        robot_stop.store(true, Ordering::Relaxed);
        for n in nodes {
            n.join().unwrap();
        }
        robot.join().unwrap();
        let b = std::fs::read(run_out.join("recording.csv")).unwrap();
        let ((a, rows), (b, _)) = (without_true_work(&a), without_true_work(&b));
        assert_eq!(rows, 1201, "header and 1200 periods");
        assert!(
            a == b,
            "the recording through the wire differs from the simulation's"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
