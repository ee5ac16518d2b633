//! The hardware emulator: the robot on the far side of the bridge's UDP link, for tests and
//! for trying the bridge without hardware.
//!
//! [`emulator_node`] is the node's command line and start; [`robot`] the robot it plays (the
//! scenario's model through `bridge::Emulator`) and its end of the link; its loops are
//! [`realtime`] (a clock of its own, at any phase and drift against the host's grid) and
//! [`lockstep`] (one step per command); [`grace`] how it ends (it obeys the bridge's stop).
//!
//! It knows only what a robot would: the wire, its own dynamics and clock. Nothing of the
//! controllers or the bus.

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod emulator_node;
mod grace;
pub mod lockstep;
pub mod realtime;
pub mod robot;

pub use emulator_node::{EmulatorArgs, emulator_main};
