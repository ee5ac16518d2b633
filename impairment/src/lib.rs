//! What a real link does to a message stream: a fixed delay, a random jitter, random losses, a
//! burst outage ([`Impairment`]), applied on the receiving side of a channel
//! ([`ImpairedChannel`]), outside the control laws.
//!
//! Pure logic on message stamps, no transport: the in-process simulation (`sim`), the
//! scenarios' validation (`scenario`) and the node processes (through `transport`'s ports) use
//! the same code, so they drop and jitter the same messages.

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod impairment;

pub use impairment::{
    ChannelCounts, ChannelPlan, Clock, Fate, ImpairedChannel, Impairment, InvalidImpairment,
    MAX_BUFFER, MAX_LATENCY_S,
};
