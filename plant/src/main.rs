//! The `plant` binary. `plant dynamics` evaluates the model on JSON lines from stdin.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use model::{Model, ModelOptions};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(version, about = "The satellite + arm plant")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Read states as JSON lines on stdin, write accelerations, H, c, end-effector pose,
    /// momentum and kinetic energy as JSON lines on stdout.
    Dynamics {
        /// URDF of the robot.
        #[arg(long, default_value = "robots/satellite_lwr.urdf")]
        model: PathBuf,
        /// End-effector link (default: the only leaf link).
        #[arg(long)]
        ee_link: Option<String>,
        /// A link whose inertia breaks the triangle inequality, loaded anyway (repeatable; the
        /// paper robot needs `lwr_link_4`, its Table I inertia).
        #[arg(long = "accept-nonphysical-inertia", value_name = "LINK")]
        accept_nonphysical_inertia: Vec<String>,
    },
}

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("plant: error: {}", in_this_tools_words(&format!("{e:#}")));
            ExitCode::FAILURE
        }
    }
}

/// The model's error names the opt-in as a scenario spells it (`accept_nonphysical_inertia`,
/// the key); this tool takes it as a flag, so its hint names the flag, with the link.
fn in_this_tools_words(message: &str) -> String {
    const KEY_HINT: &str = "list the link in `accept_nonphysical_inertia` to load it anyway";
    if !message.contains(KEY_HINT) {
        return message.to_string();
    }
    let link = message
        .split_once("link `")
        .and_then(|(_, rest)| rest.split_once('`'))
        .map_or("LINK", |(name, _)| name);
    message.replace(
        KEY_HINT,
        &format!("pass `--accept-nonphysical-inertia {link}` to load it anyway"),
    )
}

fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Dynamics {
            model,
            ee_link,
            accept_nonphysical_inertia,
        } => {
            let options = ModelOptions {
                ee_link,
                accept_nonphysical_inertia,
                ..Default::default()
            };
            let model = Model::from_urdf_file(&model, &options)?;
            for w in &model.nonphysical_inertia {
                eprintln!("plant: warning: {w}");
            }
            let stdin = std::io::stdin().lock();
            let stdout = std::io::stdout().lock();
            let bad = plant::run_dynamics_tool(&model, stdin, stdout, std::io::stderr())
                .context("reading stdin or writing stdout")?;
            Ok(if bad == 0 {
                ExitCode::SUCCESS
            } else {
                eprintln!("plant: {bad} bad line(s)");
                ExitCode::FAILURE
            })
        }
    }
}
