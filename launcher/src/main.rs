//! `launcher`: runs the paper's scenarios.
//!
//! * `launcher run SCENARIO --mode lockstep|realtime`: the four node processes over iceoryx2.
//! * `launcher sim SCENARIO [--out DIR]`: the deterministic multi-rate simulation in one process.
//! * `launcher report DIR`: redraws the figures of a recording.
//! * `launcher sweep SCENARIO`: a stability map over `T_b` and the base damping or a delay.
//! * `launcher campaign run|show|merge|report|slurm`: Monte Carlo campaigns.
//! * `launcher init ROBOT.urdf --ee LINK ...`: a scenario for that robot, then `sim` on it.

mod campaign_command;
mod init_command;
mod provenance;
mod report_command;
mod run_command;
mod scenario_args;
mod sim_command;
mod summary_text;
mod sweep_command;
mod view_args;

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    version,
    about = "Multi-rate control of a manipulator on an actuated base"
)]
struct Cli {
    /// More log output of this project's crates (-v debug, -vv trace); RUST_LOG overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario as four processes (plant, arm, base, passivity) over iceoryx2.
    Run(run_command::RunArgs),
    /// Run a scenario in one process on virtual time (same schedule as the nodes).
    #[command(
        mut_arg("out", |a| a.help(
            "Output folder for the recording, summary.json and the figures; default a fresh \
             `out/<scenario>-<UTC time>/`. A folder that holds an earlier run is refused unless \
             --force"
        )),
        mut_arg("no_figures", |a| a.help("Skip drawing the figures")),
        mut_arg("impair", |a| a.help("Impair a channel, as for `run`")),
    )]
    Sim {
        #[command(flatten)]
        args: scenario_args::ScenarioArgs,
        #[command(flatten)]
        view: view_args::ViewArgs,
    },
    /// Draw the figures of a recording again.
    Report { dir: PathBuf },
    /// Stability map: verdict and worst settled error over T_b and a second parameter, PC off and
    /// on (at most 4096 cells per map; Ctrl-C writes what is done).
    Sweep(sweep_command::SweepArgs),
    /// Monte Carlo campaigns: show a run's scenario, run (sharded, resumable), merge, report,
    /// Slurm job arrays.
    Campaign(campaign_command::CampaignArgs),
    /// Write a scenario for a robot (start pose, arm and base gains, the PC) and run it in sim.
    Init(Box<init_command::InitArgs>),
    /// Run one node on this computer, over the Zenoh link to the plant's host (README,
    /// "Several hosts"): `launcher node base_ctrl SCENARIO --connect tcp/ADDR:PORT`.
    #[cfg(feature = "zenoh")]
    Node(nodes::remote_node::RemoteNodeArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.verbose > 0 && std::env::var_os("RUST_LOG").is_none() {
        // SAFETY: before any thread is started; the node processes inherit it.
        unsafe { std::env::set_var("RUST_LOG", runtime::logging::filter_directives(cli.verbose)) };
    }
    // SAFETY: as above; the nodes log through the launcher's stderr, coloured as its own.
    unsafe {
        std::env::set_var(
            runtime::logging::COLOUR_ENV,
            if runtime::logging::colour() { "1" } else { "0" },
        )
    };
    runtime::logging::init(cli.verbose);
    match run(cli.command) {
        Ok(code) => code,
        Err(e) => {
            runtime::progress::eprint_line(&format!("launcher: error: {e:#}"));
            ExitCode::from(runtime::usage::error_status(&e))
        }
    }
}

fn run(command: Command) -> Result<ExitCode> {
    match command {
        Command::Sim { args, view } => sim_command::sim(&sim_command::SimOptions {
            scenario: &args.scenario,
            out: args.out.as_deref(),
            force: args.force,
            figures: !args.no_figures,
            overrides: args.overrides(),
            view: view.check()?,
        }),
        Command::Run(args) => {
            args.check()?;
            run_command::run(&args.options())
        }
        Command::Sweep(args) => sweep_command::sweep(&args),
        Command::Campaign(args) => campaign_command::campaign(&args),
        Command::Report { dir } => report_command::run(&dir),
        Command::Init(args) => init_command::init(&args),
        #[cfg(feature = "zenoh")]
        Command::Node(args) => nodes::remote_node::remote_node(&args).map(|()| ExitCode::SUCCESS),
    }
}
