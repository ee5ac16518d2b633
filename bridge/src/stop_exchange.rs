//! The stop exchange at the end of a run (contract section 9): the stop packet, resent until a
//! state with the stopped bit answers it.
//!
//! `last_tick` of each stop packet is the tick of the newest state the bridge had accepted when
//! it sent that packet. The robot usually has a newer one in flight: in lock-step it steps under
//! the run's last command before the stop reaches it, so the state that acknowledges the stop
//! is one tick above the first stop packet's `last_tick`. A resend carries the newest tick
//! accepted meanwhile (the states that came in between, acknowledging or not).

use crate::wire::{STATUS_STOPPED, StateMsg, StopMsg, StopReason};

#[derive(Clone, Copy, Debug)]
pub struct StopExchange {
    reason: StopReason,
    /// Tick of the newest state accepted (0: none).
    last_tick: u64,
    /// Tick of the state that acknowledged the stop.
    acknowledged: Option<u64>,
}

impl StopExchange {
    /// A stop for `reason`; `last_tick` is the newest state accepted before it (0: none).
    pub fn new(reason: StopReason, last_tick: u64) -> Self {
        Self {
            reason,
            last_tick,
            acknowledged: None,
        }
    }

    /// The stop packet to send now.
    pub fn message(&self) -> StopMsg {
        StopMsg {
            reason: self.reason.code(),
            last_tick: self.last_tick,
        }
    }

    /// A state accepted during the exchange; `true` if it acknowledges the stop.
    pub fn state(&mut self, s: &StateMsg) -> bool {
        self.last_tick = self.last_tick.max(s.tick);
        if s.status & STATUS_STOPPED != 0 && self.acknowledged.is_none() {
            self.acknowledged = Some(s.tick);
        }
        self.acknowledged.is_some()
    }

    /// The tick of the acknowledging state, if one came.
    pub fn acknowledged(&self) -> Option<u64> {
        self.acknowledged
    }

    /// Tick of the newest state accepted so far.
    pub fn last_tick(&self) -> u64 {
        self.last_tick
    }

    pub fn reason(&self) -> StopReason {
        self.reason
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::STATUS_SAFE;

    #[test]
    fn a_resend_carries_the_newest_tick_and_the_stopped_bit_acknowledges() {
        let mut x = StopExchange::new(StopReason::Finished, 41);
        assert_eq!(x.message().last_tick, 41);
        let stepped = StateMsg {
            tick: 42,
            ..StateMsg::default()
        };
        assert!(!x.state(&stepped));
        assert_eq!(x.message().last_tick, 42);
        let ack = StateMsg {
            tick: 42,
            status: STATUS_SAFE | STATUS_STOPPED,
            ..StateMsg::default()
        };
        assert!(x.state(&ack));
        assert_eq!(x.acknowledged(), Some(42));
        assert_eq!(x.message().reason, StopReason::Finished.code());
    }
}
