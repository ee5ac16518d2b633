//! Monte Carlo campaigns over a scenario (issue 26).
//!
//! A campaign file ([`CampaignFile`]) names a base scenario, a number of runs, a seed and a
//! dispersion per parameter. Run `i`'s parameters depend on the seed and `i` alone
//! ([`draw::Stream`]), so that any run is made again without the others
//! ([`Campaign::run_scenario`]). Results go, one row per finished run, to an append-only file
//! that survives a crash ([`results_file`]); the statistics of a report are here too
//! ([`wilson`], [`quantile`], [`spearman`]).
//!
//! It must not know threads, processes or the command line: the launcher runs the campaign.

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod campaign_file;
mod dispersion;
pub mod distribution;
pub mod draw;
mod error;
mod key_path;
pub mod quantile;
pub mod results_file;
mod row;
mod run_scenario;
pub mod spearman;
pub mod wilson;

pub use campaign_file::{Campaign, CampaignFile, ChannelSeed};
pub use dispersion::{Apply, Dispersion};
pub use distribution::Distribution;
pub use error::CampaignError;
pub use results_file::{Header, ResultsFile, Shard};
pub use row::{Row, row_of};
pub use run_scenario::RunScenario;
