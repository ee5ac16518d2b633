//! The hardware bridge: the control stack's plant replaced by a robot on the far side of a UDP
//! link.
//!
//! [`wire`] is the versioned, checksummed packet format; [`Link`] one end of the link, with the
//! gate that rejects and counts every bad datagram so that none reaches the controllers;
//! [`LinkWatchdog`] the robot side's reaction to silence; [`Emulator`] the robot itself (the
//! plant's dynamics behind the wire), so that the bridge can be tested end to end without
//! hardware. The contract a real robot implements is `docs/hardware_contract.md`.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod config;
mod delay_queue;
mod emulator;
mod link;
mod link_watchdog;
mod sequence;
pub mod wire;

pub use config::{BridgeConfig, LINK_DELAY_ENV};
pub use delay_queue::DelayQueue;
pub use emulator::Emulator;
pub use link::{Gate, Link, LinkCounts};
pub use link_watchdog::{LinkHealth, LinkWatchdog};
pub use sequence::{SeqTracker, WINDOW};
pub use wire::{CommandMsg, Kind, Packet, Payload, StateMsg, WireError};

/// How far into each period `T_m` (percent) the bridge sends the commands: after the arm (20 %)
/// and the observer and base controller (40 %) have published, so the hardware applies them
/// from its next period on, as the simulated plant does.
pub const BRIDGE_PHASE: u64 = 80;
