//! Sequence tracking: which packets are new.
//!
//! State and commands are latest-value signals: a packet older than the newest one accepted
//! carries nothing the receiver may still use, and acting on it would step back in time. So
//! only a sequence number above the newest is accepted; the rest are told apart (as in the
//! anti-replay window of IPsec) so that the counters say what the link does: a number seen
//! before is a duplicate, an unseen one within the last [`WINDOW`] is out of order, anything
//! older is a replay or a stale packet.

use crate::WireError;

/// How many sequence numbers below the newest are remembered.
pub const WINDOW: u64 = 64;

#[derive(Clone, Copy, Debug, Default)]
pub struct SeqTracker {
    newest: Option<u64>,
    /// Bit `i`: `newest - i` was seen (bit 0 is the newest itself).
    seen: u64,
}

impl SeqTracker {
    /// Accepts `seq` (and remembers it) if it is newer than every accepted one.
    pub fn check(&mut self, seq: u64) -> Result<(), WireError> {
        let Some(newest) = self.newest else {
            self.newest = Some(seq);
            self.seen = 1;
            return Ok(());
        };
        if seq > newest {
            let shift = seq - newest;
            self.seen = if shift >= WINDOW {
                0
            } else {
                self.seen << shift
            } | 1;
            self.newest = Some(seq);
            return Ok(());
        }
        let age = newest - seq;
        if age >= WINDOW {
            return Err(WireError::Replayed { seq, newest });
        }
        if self.seen & (1 << age) != 0 {
            return Err(WireError::Duplicate { seq });
        }
        // Remember it, so a second copy counts as a duplicate.
        self.seen |= 1 << age;
        Err(WireError::OutOfOrder { seq, newest })
    }

    pub fn newest(&self) -> Option<u64> {
        self.newest
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_duplicate_out_of_order_replayed() {
        let mut t = SeqTracker::default();
        assert_eq!(t.check(10), Ok(()));
        assert_eq!(t.check(10), Err(WireError::Duplicate { seq: 10 }));
        assert_eq!(t.check(12), Ok(()));
        assert_eq!(
            t.check(11),
            Err(WireError::OutOfOrder {
                seq: 11,
                newest: 12
            })
        );
        assert_eq!(t.check(11), Err(WireError::Duplicate { seq: 11 }));
        assert_eq!(t.check(10), Err(WireError::Duplicate { seq: 10 }));
        assert_eq!(t.check(200), Ok(()));
        assert_eq!(
            t.check(12),
            Err(WireError::Replayed {
                seq: 12,
                newest: 200
            })
        );
        assert!(t.check(200 - WINDOW + 1).is_err());
        assert_eq!(t.check(u64::MAX), Ok(()));
        assert_eq!(t.newest(), Some(u64::MAX));
    }
}
