//! The baseline: a bare loop on absolute deadlines of the fast period `t_m_s` beside the nodes, like
//! cyclictest, under the scheduling a node of its rate would get. What the operating system
//! gives, to compare the stack's timing figures with (the `baseline` row of the timing table).

use crate::node::Mode;
use crate::rt_sched::{self, Permission, Placement, Plan, Policy, plan};
use serde_json::Value;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;

/// The running baseline loop.
pub struct Baseline {
    stop: Arc<AtomicBool>,
    thread: JoinHandle<Option<Value>>,
}

impl Baseline {
    /// Starts the loop of period `t_m_s` (s) in real time, scheduled as `rt` and `placement`
    /// give a loop of that rate where `perm` permits; `None` in lock-step (no deadlines to
    /// measure).
    pub fn start(
        mode: Mode,
        t_m_s: f64,
        (rt, placement): (Policy, Placement),
        perm: Option<&Permission>,
    ) -> Option<Self> {
        if mode != Mode::Realtime {
            return None;
        }
        let stop = Arc::new(AtomicBool::new(false));
        let period = (t_m_s * 1e9) as u64;
        let plan = perm.map_or_else(Plan::default, |p| plan("baseline", rt, placement, p));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || run_loop(period, &plan, &flag));
        Some(Self { stop, thread })
    }

    /// Stops the loop; its timing statistics (`LoopStats` JSON with its `sched`), or `None`
    /// if it could not measure.
    pub fn stop(self) -> Option<Value> {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().ok().flatten()
    }
}

/// The loop: sleep to the next deadline, count the wake-up, skip the deadlines missed.
fn run_loop(period: u64, plan: &Plan, stop: &AtomicBool) -> Option<Value> {
    let mut stats = transport::LoopStats::new("baseline").ok()?;
    transport::deadline::tighten_timer_slack();
    rt_sched::apply("baseline", plan);
    let sched = rt_sched::describe();
    let mut next = transport::deadline::now_ns() + period;
    while !stop.load(Ordering::Relaxed) {
        transport::deadline::sleep_until(next);
        let woke = transport::deadline::now_ns();
        let done = transport::deadline::now_ns();
        stats.cycle(next, woke, done, period);
        let skipped;
        (next, skipped) = transport::deadline::skip_missed(next + period, period, done);
        stats.skip(skipped);
    }
    let mut v = stats.to_json();
    if let Some(obj) = v.as_object_mut() {
        obj.insert("sched".into(), sched);
    }
    Some(v)
}
