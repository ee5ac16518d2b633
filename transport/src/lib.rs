//! How the nodes talk: iceoryx2 zero-copy shared memory.
//!
//! * [`Transport`] and its ports ([`Publish`], [`Drain`], [`Notify`], [`Listen`]): the one
//!   interface the runners use; [`Bus`] (iceoryx2) and [`MemoryBus`] (one process, tests)
//!   implement it.
//! * [`Topic`]: each message type has one topic, named `<run>/<node>/<what>`.
//! * [`Bus`]: a node's iceoryx2 node with the run's isolated configuration; opens a publisher,
//!   a latest-value subscriber, a wake-up notifier or listener in one line each.
//! * [`deadline`]: sleeping until absolute deadlines of the monotonic clock (1 kHz loops).
//!
//! Channel impairments (delay, jitter, losses, outages) are the `impairment` crate's: pure
//! logic, which a node applies to what its [`Subscriber`]s receive.
//! * [`cleanup_stale`]: removes what crashed runs left behind.
//!
//! It must not know the control laws or the schedule's order: it moves messages and wake-ups; the
//! runners (`runtime`) decide when.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod bus;
pub mod deadline;
mod error;
mod loop_stats;
mod memory_bus;
mod ports;
mod topic;

pub use bus::{
    Bus, Listener, MAX_BUFFER, Notifier, Publisher, Subscriber, alive_nodes, cleanup_stale,
    remove_run_files, run_config,
};
pub use error::TransportError;
pub use loop_stats::LoopStats;
pub use memory_bus::{
    MemoryBus, MemoryListener, MemoryNotifier, MemoryPublisher, MemorySubscriber,
};
pub use ports::{Drain, Listen, Notify, Publish, Transport};
pub use topic::Topic;
