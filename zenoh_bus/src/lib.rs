//! The stack's transport across hosts: [`ZenohBus`], a [`transport::Transport`] over one
//! Zenoh peer link on explicit TCP endpoints (no scouting), carrying the same `#[repr(C)]`
//! messages as the shared-memory bus, each behind a header checked on receipt ([`frame`]);
//! a frame that fails the check is counted and dropped, never decoded. Peers authenticate with
//! Zenoh's user/password scheme ([`Credentials`]).
//!
//! Zenoh runs its own tokio runtime threads; the ports here only lock a mutex and hand a
//! buffer over, and are meant for the 2 Hz base link and its gateway, not a 1 kHz loop.
//!
//! It must not know the control laws or the runners: it is a `Transport`, plugged into the
//! runtime's runners like the shared-memory bus.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod bus;
pub mod frame;
mod link_config;
mod link_stats;

pub use bus::{ZenohBus, ZenohListener, ZenohNotifier, ZenohPublisher, ZenohSubscriber};
pub use link_config::{Credentials, LinkConfig, Side, check_endpoint};
pub use link_stats::{LinkReport, TopicLatency};

/// The link could not be configured or opened.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    #[error("link configuration: {0}")]
    Config(String),
    #[error("zenoh: {0}")]
    Zenoh(String),
}
