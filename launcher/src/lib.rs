//! What the node binaries share: their command line, the stop flag, logging, and the two
//! clocks. Each node binary (`src/bin/*_node.rs`) is a thin loop around its unit.

pub mod node;
pub mod plant_inputs;
pub mod progress;
pub mod rt_sched;
