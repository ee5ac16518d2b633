//! `launcher`: runs the paper's scenarios.
//!
//! * `launcher run SCENARIO --mode lockstep|realtime`: the four node processes over iceoryx2.
//! * `launcher sim SCENARIO [--out DIR]`: the deterministic multi-rate simulation in one process.
//! * `launcher report DIR`: redraws the figures of a recording.
//! * `launcher sweep SCENARIO`: a stability map over `T_b` and the base damping or a delay.

mod remote_hosts;
mod run_args;
mod run_command;
mod scenario_args;
mod sim_command;
mod sweep_command;
mod view_args;

use anyhow::Result;
use clap::{Parser, Subcommand};
use launcher::usage::UsageError;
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
    Run(run_args::RunArgs),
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
    /// Run one node on this computer, over the Zenoh link to the plant's host (README,
    /// "Several hosts"): `launcher node base_ctrl SCENARIO --connect tcp/ADDR:PORT`.
    #[cfg(feature = "zenoh")]
    Node(launcher::remote_node::RemoteNodeArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.verbose > 0 && std::env::var_os("RUST_LOG").is_none() {
        // SAFETY: before any thread is started; the node processes inherit it.
        unsafe {
            std::env::set_var(
                "RUST_LOG",
                launcher::logging::filter_directives(cli.verbose),
            )
        };
    }
    // SAFETY: as above; the nodes log through the launcher's stderr, coloured as its own.
    unsafe {
        std::env::set_var(
            launcher::logging::COLOUR_ENV,
            if launcher::logging::colour() {
                "1"
            } else {
                "0"
            },
        )
    };
    launcher::logging::init(cli.verbose);
    match run(cli.command) {
        Ok(code) => code,
        Err(e) => {
            launcher::progress::eprint_line(&format!("launcher: error: {e:#}"));
            ExitCode::from(launcher::usage::error_status(&e))
        }
    }
}

fn usage(message: String) -> anyhow::Error {
    UsageError(message).into()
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
        Command::Report { dir } => report_command(&dir),
        #[cfg(feature = "zenoh")]
        Command::Node(args) => {
            launcher::remote_node::remote_node(&args).map(|()| ExitCode::SUCCESS)
        }
    }
}

/// `launcher report DIR`: the figures again, titled from the run's `summary.json` when there
/// is one.
fn report_command(dir: &std::path::Path) -> Result<ExitCode> {
    let csv = dir.join(report::RECORDING_FILE);
    if !dir.is_dir() {
        return Err(usage(format!(
            "{}: no such folder; `launcher sim` or `launcher run` write one (--out DIR)",
            dir.display()
        )));
    }
    if !csv.is_file() {
        return Err(usage(format!(
            "{}: no {} in this folder; `launcher sim` or `launcher run` write one (--out DIR)",
            dir.display(),
            report::RECORDING_FILE
        )));
    }
    let title = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .map(|v| launcher::verdict_text::figure_title(&v))
        .unwrap_or_default();
    let mut written = report::render_run_titled(dir, &title)?;
    written.extend(report::render_tracking_titled(dir, &title)?);
    for p in written {
        println!("{}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}
