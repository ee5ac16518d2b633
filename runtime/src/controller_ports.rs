//! What a controller node is to its runner: a unit of the schedule with ports around it.
//!
//! The runners ([`crate::lockstep_runner`], [`crate::realtime_runner`]) own the loop, the
//! clock, the wake-ups and the loop statistics; a [`ControllerPorts`] owns the unit (a control
//! law of `arm_ctrl`, `base_ctrl` or `passivity`), its subscribers and publisher, the channel
//! impairments on its inputs and the staleness watch. The same unit functions run in
//! `launcher sim` (`sim::run`), so the three runners differ only in how time passes and how
//! messages travel.

use anyhow::Result;
use schedule::NodeId;

/// What one period of a controller took in and gave out, for its runner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PeriodDone {
    /// The newest plant period seen (the schedule's `k` in lock-step).
    pub tick: u64,
    /// The plant period of the fresh state this period answered, if one.
    pub answered: Option<u64>,
    /// The plant's stamp (ns) of the newest state taken in this period, if one came.
    pub state_stamp: Option<u64>,
}

/// A controller unit with its ports.
pub trait ControllerPorts {
    /// Which unit of the schedule it is.
    fn id(&self) -> NodeId;

    /// One period. `wall_ns`: now on the monotonic clock in real time; `None` on virtual time,
    /// where now is the newest plant period. Takes what arrived (through the channels'
    /// impairments), computes where the schedule says so, publishes.
    fn period(&mut self, wall_ns: Option<u64>, plan: &schedule::Schedule) -> Result<PeriodDone>;

    /// A period in which nothing woke it (real time, `--trigger state`): its inputs are one
    /// period older.
    fn quiet_period(&mut self);

    /// The node's closing report: what its input channels did and how often an input went
    /// stale, on top of the runner's loop timing.
    fn report(&self, stats: &transport::LoopStats) -> serde_json::Value;
}
