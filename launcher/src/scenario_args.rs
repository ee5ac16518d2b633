//! The flags `launcher run` and `launcher sim` both take: the scenario, where its files go and
//! what overrides it. Written once so the two subcommands cannot drift apart; the help texts are
//! `run`'s, and `sim` words three of them its own way (`mut_arg` on its variant in `main.rs`).

use std::path::PathBuf;

#[derive(Clone, Debug, clap::Args)]
pub struct ScenarioArgs {
    pub scenario: PathBuf,
    /// Output folder; default a fresh `out/<scenario>-<UTC time>/`. A folder that holds
    /// an earlier run is refused unless --force.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// With --out: remove the files of an earlier run in that folder first (only the
    /// files this tool writes).
    #[arg(long)]
    pub force: bool,
    /// Simulated time (s) in place of the scenario's `duration_s`.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    #[arg(long)]
    pub no_figures: bool,
    /// Impair a channel: `CHANNEL:key=value[,key=value]` with CHANNEL a channel name
    /// (`base_to_plant`, ...), `base` (every link of the base controller) or `all`, keys
    /// `delay_s`, `jitter_s`, `drop_probability`, `outage_start_s`, `outage_duration_s`.
    /// Repeatable; applied on top of the scenario's `[channels]`.
    #[arg(long, value_name = "CHANNEL:KEY=VALUE,...")]
    pub impair: Vec<String>,
}

impl ScenarioArgs {
    /// What the flags change in the scenario file.
    pub fn overrides(&self) -> scenario::Overrides {
        scenario::Overrides {
            impair: self.impair.clone(),
            duration_s: self.duration,
        }
    }
}
