//! `launcher campaign`: Monte Carlo campaigns (issue 26). The campaign file, the draws, the
//! results, the pool the runs go on, the report and the Slurm scripts are the `campaign`
//! crate's; this parses the commands, shows the progress, submits and prints.

mod merge;
mod report;
mod run;
mod show;
mod slurm;

use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Debug, clap::Args)]
pub struct CampaignArgs {
    #[command(subcommand)]
    pub command: CampaignCommand,
}

#[derive(Clone, Debug, clap::Subcommand)]
pub enum CampaignCommand {
    /// Write run I's scenario (a file `launcher sim` runs, with that run's result bit for bit).
    Show {
        file: PathBuf,
        #[arg(long)]
        run: u64,
        /// Write it here; default stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run the campaign (or one shard of it) on threads, without recording, appending one row
    /// per finished run to a results file that survives a crash; runs again what is not done.
    Run(run::RunArgs),
    /// Join the shards' results in DIR into DIR/results.jsonl (sorted by run).
    Merge {
        dir: PathBuf,
        /// Replace an existing DIR/results.jsonl.
        #[arg(long)]
        force: bool,
    },
    /// Statistics, worst cases, sensitivities and figures of the results in DIR.
    Report {
        dir: PathBuf,
        /// The campaign file, for the commands that reproduce the worst runs; default the one
        /// `campaign run` noted in DIR/campaign.txt.
        #[arg(long)]
        campaign: Option<PathBuf>,
    },
    /// Write an sbatch script of a job array (one shard per task) and a merge job after it;
    /// --submit submits both.
    Slurm(slurm::SlurmArgs),
}

/// Loads a campaign file; its errors are the user's (exit status 2, as a bad scenario's).
pub(crate) fn load(file: &std::path::Path) -> Result<campaign::Campaign> {
    campaign::Campaign::load(file)
        .map_err(|e| anyhow::Error::new(runtime::usage::UsageError(e.to_string())))
}

/// A campaign error, said as bad usage (exit status 2) where it is the user's: a folder with
/// no results.
pub(crate) fn usage(e: campaign::CampaignError) -> anyhow::Error {
    match e {
        campaign::CampaignError::NoResults { .. } => {
            anyhow::Error::new(runtime::usage::UsageError(e.to_string()))
        }
        e => e.into(),
    }
}

pub fn campaign(a: &CampaignArgs) -> Result<ExitCode> {
    match &a.command {
        CampaignCommand::Show { file, run, out } => show::show(file, *run, out.as_deref()),
        CampaignCommand::Run(r) => run::run(r),
        CampaignCommand::Merge { dir, force } => merge::merge(dir, *force),
        CampaignCommand::Report { dir, campaign } => report::report(dir, campaign.as_deref()),
        CampaignCommand::Slurm(s) => slurm::slurm(s),
    }
}
