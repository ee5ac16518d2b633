//! The interface every transport implements: what a node's runner and ports need of one, and
//! nothing of how messages travel. [`crate::Bus`] (iceoryx2, shared memory within a host) and
//! [`crate::MemoryBus`] (in one process, for tests without processes) implement it; a transport
//! across hosts is one more implementation, not a change to every node.
//!
//! Semantics every implementation keeps: a subscriber queues up to its depth and drops the
//! oldest beyond; a notification wakes the listener of the named node, ids coalesce into a bit
//! mask; nothing blocks but [`Listen::wait_ids`].

use crate::{Topic, TransportError};
use schedule::NodeId;
use std::time::Duration;

/// Sends one topic's messages.
pub trait Publish<T: Topic> {
    fn send(&self, value: &T) -> Result<(), TransportError>;
}

/// Receives one topic's messages, oldest first.
pub trait Drain<T: Topic> {
    /// Hands every queued message to `f`, oldest first; returns how many.
    fn drain(&self, f: impl FnMut(T)) -> Result<usize, TransportError>;
    /// The newest message since the last call, if any (older ones are dropped).
    fn latest(&self) -> Result<Option<T>, TransportError> {
        let mut out = None;
        self.drain(|v| out = Some(v))?;
        Ok(out)
    }
}

/// Wakes one node.
pub trait Notify {
    fn notify(&self) -> Result<(), TransportError> {
        self.notify_id(0)
    }
    /// Wakes the listener with event `id` (0 to 63).
    fn notify_id(&self, id: usize) -> Result<(), TransportError>;
}

/// Sleeps until woken.
pub trait Listen {
    /// Waits up to `timeout`; the event ids received as a bit mask (0 on timeout), every
    /// pending one drained.
    fn wait_ids(&self, timeout: Duration) -> Result<u64, TransportError>;
    /// As [`Listen::wait_ids`]; true if woken.
    fn wait(&self, timeout: Duration) -> Result<bool, TransportError> {
        Ok(self.wait_ids(timeout)? != 0)
    }
}

/// A transport: opens the four kinds of port of one node.
pub trait Transport {
    type Publisher<T: Topic>: Publish<T>;
    type Subscriber<T: Topic>: Drain<T>;
    type Notifier: Notify;
    type Listener: Listen;

    fn publisher<T: Topic>(&self) -> Result<Self::Publisher<T>, TransportError>;
    /// A subscriber that queues up to `depth` messages (oldest dropped beyond).
    fn subscriber_buffered<T: Topic>(
        &self,
        depth: usize,
    ) -> Result<Self::Subscriber<T>, TransportError>;
    /// Wakes node `to`.
    fn notifier(&self, to: NodeId) -> Result<Self::Notifier, TransportError>;
    /// Sleeps until woken as node `me`.
    fn listener(&self, me: NodeId) -> Result<Self::Listener, TransportError>;
}

impl<T: Topic> Publish<T> for crate::Publisher<T> {
    fn send(&self, value: &T) -> Result<(), TransportError> {
        crate::Publisher::send(self, value)
    }
}

impl<T: Topic> Drain<T> for crate::Subscriber<T> {
    fn drain(&self, f: impl FnMut(T)) -> Result<usize, TransportError> {
        crate::Subscriber::drain(self, f)
    }
}

impl Notify for crate::Notifier {
    fn notify(&self) -> Result<(), TransportError> {
        crate::Notifier::notify(self)
    }
    fn notify_id(&self, id: usize) -> Result<(), TransportError> {
        crate::Notifier::notify_id(self, id)
    }
}

impl Listen for crate::Listener {
    fn wait_ids(&self, timeout: Duration) -> Result<u64, TransportError> {
        crate::Listener::wait_ids(self, timeout)
    }
}

impl Transport for crate::Bus {
    type Publisher<T: Topic> = crate::Publisher<T>;
    type Subscriber<T: Topic> = crate::Subscriber<T>;
    type Notifier = crate::Notifier;
    type Listener = crate::Listener;

    fn publisher<T: Topic>(&self) -> Result<Self::Publisher<T>, TransportError> {
        crate::Bus::publisher(self)
    }
    fn subscriber_buffered<T: Topic>(
        &self,
        depth: usize,
    ) -> Result<Self::Subscriber<T>, TransportError> {
        crate::Bus::subscriber_buffered(self, depth)
    }
    fn notifier(&self, to: NodeId) -> Result<Self::Notifier, TransportError> {
        crate::Bus::notifier(self, to)
    }
    fn listener(&self, me: NodeId) -> Result<Self::Listener, TransportError> {
        crate::Bus::listener(self, me)
    }
}
