//! The bridge node's loops: the plant's place on the bus taken by a robot on the far side of
//! the UDP link (`bridge`'s wire format, link and watchdog).
//!
//! [`bridge_node`] is the node's start, its hand-shake with the robot and its stop; its loops
//! are [`realtime`] (the bus's `T_m` grid, the robot's state rolled forward by the predictor)
//! and [`lockstep`] (one robot step per command, `launcher sim`'s recording byte for byte);
//! [`recording`] and [`report`] write the run's files and the node's timing report from what
//! it measured. It runs over any transport (`transport::Transport`), so a test runs it as a
//! thread beside the controllers and the emulated robot.
//!
//! It knows the wire and the runtime; no control law, and nothing of the robot behind the link
//! but what the wire carries (the emulator is `robot_emulator`).

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod bridge_node;
mod lockstep;
mod realtime;
mod recording;
mod report;

pub use bridge_node::{BridgeArgs, Recording, bridge_main, run_bridge};
