//! The node runtime: the runners (`lockstep_runner`, `realtime_runner`, `plant_runner`, the
//! bridge's and the emulator's), each controller's ports (`arm_ports`, `base_ports`,
//! `observer_ports`, over `state_input`), the robot side's intake and hand-over
//! (`plant_inputs`, `plant_handover`), and what every node shares (`node`: command line, stop
//! flag, clocks; logging; signals; real-time scheduling). Each node binary
//! (`src/bin/*_node.rs`) is a `main` of a few lines that calls into it.

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod arm_ports;
pub mod background_threads;
pub mod base_ports;
mod bridge_lockstep;
mod bridge_realtime;
mod bridge_recording;
mod bridge_report;
pub mod bridge_runner;
pub mod controller_main;
pub mod controller_ports;
pub(crate) mod emulator_lockstep;
pub mod emulator_realtime;
pub mod emulator_runner;
pub mod endpoint;
#[cfg(feature = "zenoh")]
pub mod gateway;
#[cfg(feature = "live")]
pub mod live_proxy;
#[cfg(feature = "live")]
pub mod live_server;
pub mod live_view;
pub mod lockstep_runner;
pub mod logging;
pub mod node;
mod node_live;
pub mod observer_ports;
pub mod out_dir;
pub mod pace;
pub mod plant_handover;
pub mod plant_inputs;
pub mod plant_runner;
pub mod progress;
pub mod provenance;
pub mod realtime_runner;
#[cfg(feature = "zenoh")]
pub mod remote_node;
pub mod rt_sched;
pub mod signals;
pub mod state_input;
pub mod supervision_port;
#[cfg(test)]
mod test_nodes;
pub mod usage;
pub mod verdict_text;
