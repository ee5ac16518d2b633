//! Monte Carlo campaigns over a scenario (issue 26).
//!
//! A campaign file ([`CampaignFile`]) names a base scenario, a number of runs, a seed and a
//! dispersion per parameter. Run `i`'s parameters depend on the seed and `i` alone
//! ([`draw::Stream`]), so that any run is made again without the others
//! ([`Campaign::run_scenario`]). Results go, one row per finished run, to an append-only file
//! that survives a crash ([`results_file`], in the output folder [`results_dir`]). The runs go
//! on the threads of a [`pool`] ([`Resume`]: what a start still has to do), which a sweep's
//! cells share ([`sweep_grid`]: a map's grid, its errors naming the sweep's flags; [`cell`]: one
//! cell of it, simulated and judged; [`SweepMaps`]: the maps, `sweep.json`). A report ([`CampaignReport`]) is its tables and figures, from the statistics
//! here ([`wilson`], [`quantile`], [`spearman`]), drawn by the `report` crate; a cluster runs
//! the shards from the scripts of [`SlurmScripts`].
//!
//! It must not know processes or the command line (it starts none and parses none: the
//! launcher parses the arguments, shows the progress and submits the scripts, which name its
//! commands as text, as a sweep grid's errors name its flags), nor read a clock but to say how
//! long a run took.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod campaign_file;
mod campaign_report;
mod campaign_run;
mod dispersion;
pub mod distribution;
pub mod draw;
mod error;
mod key_path;
mod parameter_bins;
pub mod pool;
pub mod quantile;
mod report_figures;
mod report_tables;
pub mod results_dir;
pub mod results_file;
mod row;
mod run_scenario;
mod sensitivity;
mod slurm_script;
pub mod spearman;
mod sweep_cell;
mod sweep_grid;
mod sweep_maps;
mod tally;
pub mod wilson;
mod worst_runs;

pub use campaign_file::{Campaign, CampaignFile, ChannelSeed};
pub use campaign_report::CampaignReport;
pub use campaign_run::{Resume, one_run};
pub use dispersion::{Apply, Dispersion};
pub use distribution::Distribution;
pub use error::CampaignError;
pub use results_file::{Header, ResultsFile, Shard};
pub use row::{Row, row_of};
pub use run_scenario::RunScenario;
pub use slurm_script::SlurmScripts;
pub use sweep_cell::{PcVariant, YAxis, cell, cell_file};
pub use sweep_grid::{Grid, GridSpec, MAX_CELLS, sweep_grid};
pub use sweep_maps::{SweepMaps, gather, sweep_tasks};
pub use tally::Tally;
