//! The real-time runner: a controller runs on absolute deadlines of the monotonic clock at
//! its declared period and phase ([`schedule::UnitDecl`]), or, with `--trigger state`, on the
//! plant's event as it publishes a state (units of period `T_m` only). Missed periods are
//! skipped and counted, never replayed. Woken by the state, the loop counts a period without
//! one as a miss only once the plant has begun: it waits for the `T_b` grid before its first
//! period, and those waits are no misses of this loop.

use crate::controller_ports::ControllerPorts;
use crate::node::{NodeShell, Trigger};
use anyhow::Result;
use std::time::Duration;
use transport::{Listen, LoopStats, Transport, deadline};

/// A long sleep is cut into slices this long, so that a stop request is seen promptly (the
/// base controller sleeps 0.5 s).
const SLICE_NS: u64 = 100_000_000;

/// Runs `node` until the stop flag rises.
pub fn run_realtime<B: Transport>(
    shell: &NodeShell,
    bus: &B,
    node: &mut impl ControllerPorts,
    stats: &mut LoopStats,
) -> Result<()> {
    let id = node.id();
    let _rt = crate::node::realtime_setup(id.name());
    let schedule = shell.setup.schedule();
    let decl = *schedule.unit(id);
    let t_m = (shell.setup.t_m_s() * 1e9) as u64;
    let period = t_m * decl.every;
    let wake = match shell.args.trigger {
        Trigger::State if decl.every == 1 => Some(bus.listener(id)?),
        _ => None,
    };
    shell.ready(id.name());
    let mut next = deadline::aligned_start(period, decl.phase_percent * t_m / 100);
    // The plant period last answered (`--trigger state`).
    let mut answered: Option<u64> = None;
    // A state has arrived: the plant has begun its periods.
    let mut begun = false;
    while !shell.stopped() {
        match &wake {
            Some(w) => {
                if !w.wait(Duration::from_nanos(2 * period))? {
                    if begun {
                        node.quiet_period();
                        stats.miss();
                    }
                    continue;
                }
            }
            None => {
                while deadline::now_ns() + SLICE_NS < next && !shell.stopped() {
                    deadline::sleep_until(deadline::now_ns() + SLICE_NS);
                }
                deadline::sleep_until(next);
            }
        }
        let woke = deadline::now_ns();
        let done = node.period(Some(woke), &schedule)?;
        begun |= done.state_stamp.is_some();
        // Measured against the deadline, or the plant's stamp of the state that woke it.
        let reference = match wake {
            Some(_) => done.state_stamp.unwrap_or(u64::MAX).min(woke),
            None => next,
        };
        // Woken by the state: the plant's periods it did not answer are skipped.
        if let (Some(_), Some(t)) = (&wake, done.answered) {
            if let Some(last) = answered {
                stats.skip(t.saturating_sub(last + 1));
            }
            answered = Some(t);
        }
        let end = deadline::now_ns();
        stats.cycle(reference, woke, end, period);
        let skipped;
        (next, skipped) = deadline::skip_missed(next + period, period, end);
        if wake.is_none() {
            stats.skip(skipped);
        }
    }
    Ok(())
}
