//! An added one-way delay for the link: encoded datagrams wait in a preallocated ring until
//! their release time. For tests and the acceptance runs (a slow network on loopback, without
//! root or `tc netem`); zero in normal use.

use crate::wire::MAX_LEN;

struct Slot {
    due_ns: u64,
    len: usize,
    bytes: [u8; MAX_LEN],
}

/// FIFO of datagrams with release times (pushed in time order, so the head is due first).
pub struct DelayQueue {
    slots: Vec<Slot>,
    head: usize,
    len: usize,
}

impl DelayQueue {
    /// Room for `capacity` datagrams in flight, allocated here once.
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        let slots = (0..capacity)
            .map(|_| Slot {
                due_ns: 0,
                len: 0,
                bytes: [0; MAX_LEN],
            })
            .collect();
        Self {
            slots,
            head: 0,
            len: 0,
        }
    }

    /// Queues a datagram; `false` (and dropped, as a full network queue drops) when full.
    pub fn push(&mut self, due_ns: u64, bytes: &[u8]) -> bool {
        if self.len == self.slots.len() || bytes.len() > MAX_LEN {
            return false;
        }
        let i = (self.head + self.len) % self.slots.len();
        let s = &mut self.slots[i];
        s.due_ns = due_ns;
        s.len = bytes.len();
        s.bytes[..bytes.len()].copy_from_slice(bytes);
        self.len += 1;
        true
    }

    /// Release time of the head.
    pub fn next_due(&self) -> Option<u64> {
        (self.len > 0).then(|| self.slots[self.head].due_ns)
    }

    /// Hands the head to `f` if it is due at `now_ns`, and removes it.
    pub fn pop_due(&mut self, now_ns: u64, f: impl FnOnce(&[u8])) -> bool {
        match self.next_due() {
            Some(due) if due <= now_ns => {
                let s = &self.slots[self.head];
                f(&s.bytes[..s.len]);
                self.head = (self.head + 1) % self.slots.len();
                self.len -= 1;
                true
            }
            _ => false,
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn releases_in_order_when_due_and_drops_when_full() {
        let mut q = DelayQueue::new(2);
        assert!(q.push(10, b"a"));
        assert!(q.push(20, b"bb"));
        assert!(!q.push(30, b"c"));
        assert!(!q.pop_due(9, |_| {}));
        let mut got = Vec::new();
        while q.pop_due(25, |b| got.push(b.to_vec())) {}
        assert_eq!(got, vec![b"a".to_vec(), b"bb".to_vec()]);
        assert!(q.is_empty());
        assert!(q.push(40, b"d"));
        assert_eq!(q.next_due(), Some(40));
    }
}
