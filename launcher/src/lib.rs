//! What the node binaries share: their command line, the stop flag, logging, and the two
//! clocks. Each node binary (`src/bin/*_node.rs`) is a thin loop around its unit.

pub mod arm_ports;
pub mod base_ports;
mod bridge_lockstep;
mod bridge_realtime;
mod bridge_recording;
mod bridge_report;
pub mod bridge_runner;
pub mod controller_main;
pub mod controller_ports;
mod emulator_lockstep;
pub mod emulator_realtime;
pub mod emulator_runner;
pub mod lockstep_runner;
pub mod logging;
pub mod node;
pub mod observer_ports;
pub mod out_dir;
pub mod plant_handover;
pub mod plant_inputs;
pub mod plant_runner;
pub mod progress;
pub mod provenance;
pub mod realtime_runner;
pub mod rt_sched;
pub mod signals;
pub mod state_input;
pub mod usage;
pub mod verdict_text;
