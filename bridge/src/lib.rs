//! The hardware bridge: the control stack's plant replaced by a robot on the far side of a UDP
//! link.
//!
//! [`wire`] is the versioned, checksummed packet format; [`Link`] one end of the link, with the
//! gate that rejects and counts every bad datagram so that none reaches the controllers;
//! [`LinkWatchdog`] the robot side's reaction to silence; [`Emulator`] the robot itself (the
//! plant's dynamics behind the wire), so that the bridge can be tested end to end without
//! hardware. The contract a real robot implements is `docs/hardware_contract.md`.
//!
//! It must not know processes, the bus or the runners: the wire, the link and the robot's logic
//! only; the bridge node's loops are `bridge_runner`, the emulator's `robot_emulator`.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod delay_queue;
mod emulator;
mod limits;
mod link;
mod link_watchdog;
mod predictor;
mod robot_phase;
mod sequence;
mod start_pose;
mod stop_exchange;
pub mod wire;

pub use delay_queue::DelayQueue;
pub use emulator::Emulator;
pub use limits::{LimitCounts, Limits};
pub use link::{Gate, Link, LinkCounts};
pub use link_watchdog::{LinkHealth, LinkWatchdog};
pub use predictor::{PredictError, PredictionStats, Predictor};
pub use robot_phase::{PhaseStats, RobotPhase};
/// The settings live with the scenario (`[bridge]`); re-exported so the bridge reads as one API.
pub use scenario::{BridgeConfig, LINK_DELAY_ENV, Prediction, StartTolerance};
pub use sequence::{SeqTracker, WINDOW};
pub use start_pose::start_differences;
pub use stop_exchange::StopExchange;
pub use wire::{CommandMsg, Kind, Packet, Payload, StateMsg, StopMsg, StopReason, WireError};

/// When in each period `T_m` of the bus's grid (percent) the bridge looks for new commands and
/// sends them if any came since its last send: first after the arm (20 %) and the observer and
/// base controller (40 %) have published, then twice more, so that a controller or a bridge
/// woken late still gets its command to the hardware before the hardware's next period. Normally
/// only the first finds anything: one command packet per period.
pub const SEND_PHASES: [u64; 3] = [45, 65, 80];

/// Where the emulator's period starts on the bus's grid (percent): a little before the bus's
/// period, so that its state, one UDP hop and one wake-up of the bridge later, is on the bus
/// well before the arm reads it at 20 %, and the commands sent at [`SEND_PHASES`] still arrive
/// before its next period. Real hardware keeps its own clock; see the contract document.
pub const EMULATOR_PHASE: u64 = 90;
