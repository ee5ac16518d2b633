//! The node runtime: what runs a unit of the schedule as a process, on either clock.
//!
//! A controller node is a [`controller_ports::ControllerPorts`] (a unit with its subscribers,
//! publisher, channel impairments and staleness watch, [`state_input`]); a runner owns its
//! loop, its clock and its wake-ups: [`lockstep_runner`] on virtual time driven by the plant,
//! [`realtime_runner`] on absolute deadlines of the monotonic clock, and [`plant_runner`] the
//! plant's loop on both, with its intake and hand-over ([`plant_inputs`], [`plant_handover`]).
//! Around them, what every node shares: the shell ([`node`]: command line, stop flag, clocks,
//! report), [`logging`], [`signals`], real-time scheduling ([`rt_sched`]) and the placement of
//! the threads that serve a run beside its loops ([`background_threads`]), the launcher's
//! supervision channel ([`supervision_port`]), and the live view ([`live`], its server behind
//! the `live` feature). A transport is a plug-in of the runners (`transport::Transport`).
//! A run's output folder, never mixed with an earlier run's ([`out_dir`]). What a run's loops
//! measured, read back: the bare [`baseline`] loop beside the nodes (what the
//! host gives), the timing and link tables ([`timing_table`], [`link_table`]) and the
//! summary's `"link"` entry ([`link_summary`]).
//!
//! It must not know a control law beyond the unit interface: the arm, base and passivity
//! ports live in `nodes`, the bridge's loops in `bridge_runner`, the robot emulator in
//! `robot_emulator`, the command line in `launcher`. (It reaches the laws' crates only through
//! `sim`'s robot side and recorder and `scenario`'s setup, which the plant's loop uses.)

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod background_threads;
pub mod baseline;
pub mod controller_main;
pub mod controller_ports;
pub mod endpoint;
pub mod link_summary;
pub mod link_table;
pub mod live;
pub mod lockstep_runner;
pub mod log_watch;
pub mod logging;
pub mod machine_line;
pub mod node;
pub mod out_dir;
pub mod pace;
pub mod plant_handover;
pub mod plant_inputs;
pub mod plant_runner;
pub mod progress;
pub mod realtime_runner;
pub mod rt_sched;
pub mod signals;
pub mod state_input;
pub mod supervision_port;
pub mod timing_table;
pub mod usage;
