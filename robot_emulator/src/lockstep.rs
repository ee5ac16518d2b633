//! The emulator in lock-step: no clock of its own, one step per command.

use crate::grace::{GRACE_NS, Grace};
use crate::robot::report_end;
use anyhow::Result;
use bridge::{Emulator, Payload};
use runtime::node::NodeShell;
use transport::deadline;

/// How often a lock-step emulator repeats a state nobody answered.
const REPEAT_NS: u64 = 100_000_000;

/// Lock-step: no clock, one step per command that answers the current state (its echo stamp
/// is that state's, or a repeat's); the state is repeated every [`REPEAT_NS`] until then, so a
/// bridge that starts later still gets it. A stop is answered at once with the stopped state.
pub fn lockstep_loop(shell: &NodeShell, link: &mut bridge::Link, emu: &mut Emulator) -> Result<()> {
    let mut sent_at = deadline::now_ns();
    link.send(Payload::State(emu.state()), sent_at);
    let mut last_send = sent_at;
    let mut grace = Grace::default();
    while !grace.over(shell) {
        link.wait_readable(REPEAT_NS.min(GRACE_NS / 10));
        let now = deadline::now_ns();
        let mut answer = None;
        let mut stop = false;
        while let Some(p) = link.recv(now) {
            match p.payload {
                Payload::Command(c) if p.header.echo_send_ns >= sent_at => answer = Some(c),
                Payload::Stop(s) => {
                    emu.stop(&s);
                    stop = true;
                }
                _ => {}
            }
        }
        if stop {
            if let Some((s, tick)) = emu.stopped() {
                crate::grace::log_stop(tick, s.reason);
            }
            last_send = deadline::now_ns();
            link.send(Payload::State(emu.state()), last_send);
            grace.sent(emu);
        } else if let Some(c) = answer
            && emu.stopped().is_none()
        {
            emu.period(Some(&c));
            sent_at = deadline::now_ns();
            link.send(Payload::State(emu.state()), sent_at);
            last_send = sent_at;
        } else if now - last_send >= REPEAT_NS {
            link.send(Payload::State(emu.state()), now);
            last_send = now;
        }
    }
    let mut timing = serde_json::json!({ "link": link.counts() });
    if let Some(obj) = timing.as_object_mut() {
        report_end(obj, emu);
    }
    runtime::machine_line::emit(format_args!("timing {timing}"));
    runtime::machine_line::emit(format_args!("done {}", emu.plant().tick()));
    Ok(())
}
