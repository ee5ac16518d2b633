//! How the emulator ends: it obeys the bridge's stop, or gives up a grace period after a
//! signal (a robot does not end with the bridge host's Ctrl-C).

use bridge::Emulator;
use runtime::node::NodeShell;
use transport::deadline;

/// How long the emulator goes on after SIGINT or SIGTERM (ns), waiting for the bridge's stop:
/// a Ctrl-C reaches every process of the terminal at once, and a robot does not end with the
/// bridge host's signal, so it obeys the stop the bridge sends as it ends.
pub(crate) const GRACE_NS: u64 = 500_000_000;

/// The end of the emulator's loop: a signal, then a state that acknowledges the stop sent, or
/// [`GRACE_NS`].
#[derive(Default)]
pub(crate) struct Grace {
    until: Option<u64>,
    /// A state with the stopped bit went out.
    acknowledged: bool,
}

impl Grace {
    pub(crate) fn over(&mut self, shell: &NodeShell) -> bool {
        if !shell.stopped() {
            return false;
        }
        let until = *self.until.get_or_insert(deadline::now_ns() + GRACE_NS);
        self.acknowledged || deadline::now_ns() > until
    }

    /// `emu`'s state just went out.
    pub(crate) fn sent(&mut self, emu: &Emulator) {
        self.acknowledged |= emu.state().status & bridge::wire::STATUS_STOPPED != 0;
    }
}

/// The bridge's stop, said once: at info when the run ended in order (its last period, or
/// the launcher stopping it), a warning when something went wrong (the guard, a dead
/// controller, the bridge failing, a code this emulator does not know).
pub(crate) fn log_stop(tick: u64, reason_code: u32) {
    let reason = bridge::StopReason::from_code(reason_code);
    match reason {
        Some(bridge::StopReason::Finished | bridge::StopReason::Interrupted) => {
            tracing::info!(tick, ?reason, "stop received: safe state until restarted")
        }
        _ => tracing::warn!(tick, ?reason, "stop received: safe state until restarted"),
    }
}
