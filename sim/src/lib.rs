//! The multi-rate schedule of the paper on virtual time, in one process.
//!
//! The four units (plant, arm controller, base controller, passivity observer) are the very
//! ones the node processes run; here they exchange messages through `impairment::ImpairedChannel`s on virtual time
//! instead of shared memory, in the order the schedule derives from the units' declarations
//! (`schedule::paper_units`): within each fast period `T_m` the plant publishes `x(k)`; the
//! arm controller computes `tau(k)`; on update periods (`k % n == 0`) the base controller computes
//! `F_b(k_b)`; the passivity observer computes `E_obs(k)` and `F_pc(k)`; the plant integrates one
//! period under the commands it holds. Same scenario, same numbers, bit for bit.
//!
//! * `in_process`: the runner ([`run`], [`run_until`]).
//! * `schedule`: what a period produces ([`Tick`], [`TickMaker`]), the divergence [`guard`],
//!   the summary's `"inputs"` entry ([`inputs_report`]).
//! * `robot_side`: the robot's intake, watchdog and period record ([`RobotSide`]).
//! * `verdict_text`, `summary_text`: a run's `summary.json` in words, the line that says how it
//!   ended ([`verdict_text()`], [`figure_title`]) and the few lines a terminal shows
//!   ([`short_summary`]).
//!
//! It must not know processes or shared memory: the node processes reuse its robot side and
//! recorder (`runtime::plant_runner`), never the other way round.

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod decimated_channels;
mod error_envelope;
mod in_process;
mod mantissa_rounding;
mod mcap_recorder;
mod mcap_thread;
mod pose_errors;
mod protobuf_writer;
mod recorder;
pub mod recording_channels;
mod reference_columns;
mod robot_side;
mod run_end;
mod run_files;
mod schedule;
mod summarize;
mod summary;
pub mod summary_room;
mod summary_text;
mod tracking_summary;
mod verdict_text;
mod watched_writer;

pub use error_envelope::{
    ErrorEnvelope, GROWING_PER_100S, GrowthSummary, MIN_WINDOWS, TREND_FLOOR,
};
pub use in_process::{run, run_until};
pub use mantissa_rounding::{max_relative_error, round_mantissa};
pub use mcap_recorder::{
    CHUNK_BYTES, McapRecordError, McapRecorder, PRECISION_METADATA, ZSTD_LEVEL,
};
pub use mcap_thread::McapThread;
pub use pose_errors::{PoseErrors, pose_errors};
pub use recorder::{CsvRecorder, csv_header};
pub use recording_channels::recording_topics as mcap_topics;
pub use robot_side::{Commands, RobotSide, Taken};
pub use run_end::{
    Failure, Interruption, RunEnd, exit_status, input_node, signal_name, signal_number, stall_words,
};
pub use run_files::RunFiles;
pub use schedule::{GuardTrip, HeldInputs, Outcome, Tick, TickMaker, guard, inputs_report};
pub use summarize::summarize;
pub use summary::{ErrorSummary, Summary, SummaryBuilder, Verdict};
pub use summary_text::short_summary;
pub use tracking_summary::{TRACKING_FROM_S, TrackingErrors, TrackingSummary};
pub use verdict_text::{figure_title, verdict_text};
