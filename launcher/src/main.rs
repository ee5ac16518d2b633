//! `launcher`: runs the paper's scenarios.
//!
//! * `launcher run SCENARIO --mode lockstep|realtime`: the four node processes over iceoryx2.
//! * `launcher sim SCENARIO --out DIR`: the deterministic multi-rate simulation in one process.
//! * `launcher report DIR`: redraws the figures of a recording.
//! * `launcher sweep SCENARIO`: a stability map over `T_b` and the base damping or a delay.

mod run_command;
mod sim_command;
mod sweep_command;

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
    /// More log output (repeat for more); RUST_LOG overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario as four processes (plant, arm, base, passivity) over iceoryx2.
    Run {
        scenario: PathBuf,
        #[arg(long, value_enum, default_value = "lockstep")]
        mode: launcher::node::Mode,
        #[arg(long, default_value = "out/run")]
        out: PathBuf,
        /// iceoryx2 resource prefix; runs with the same prefix share (and clean up) resources.
        #[arg(long, default_value = "sat_")]
        prefix: String,
        #[arg(long)]
        no_figures: bool,
        /// Impair a channel: `CHANNEL:key=value[,key=value]` with CHANNEL a channel name
        /// (`base_to_plant`, ...), `base` (every link of the base controller) or `all`, keys
        /// `delay_s`, `jitter_s`, `drop_probability`, `outage_start_s`, `outage_duration_s`.
        /// Repeatable; applied on top of the scenario's `[channels]`.
        #[arg(long, value_name = "CHANNEL:KEY=VALUE,...")]
        impair: Vec<String>,
        /// Real time only: what starts the arm's and the observer's periods, their own
        /// deadlines (free-running) or the plant's event as it publishes a state.
        #[arg(long, value_enum, default_value = "deadline")]
        trigger: launcher::node::Trigger,
        /// Lock-step: the CPU all nodes run on (default: the last one this process may use;
        /// their periods hand over one to the next, and same-CPU wake-ups are the cheap ones).
        #[arg(long)]
        cpu: Option<usize>,
        /// What plays the robot: the simulated plant node, or the hardware emulator behind the
        /// UDP bridge (in lock-step the emulator steps once per command).
        #[arg(long, value_enum, default_value = "sim")]
        plant: run_command::PlantSide,
        /// With --plant bridge: delay added to every datagram on the link, each way (ms);
        /// overrides the scenario's `bridge.link_delay_s`.
        #[arg(long)]
        link_delay_ms: Option<f64>,
        /// With --plant bridge: an external robot at this address (it receives the commands
        /// there and sends its states from there) instead of the emulator; overrides the
        /// scenario's `bridge.hardware_addr`.
        #[arg(long, value_name = "ADDR:PORT")]
        robot: Option<std::net::SocketAddr>,
    },
    /// Run a scenario in one process on virtual time (same schedule as the nodes).
    Sim {
        scenario: PathBuf,
        /// Output folder for recording.csv, summary.json and the figures.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Skip drawing the figures.
        #[arg(long)]
        no_figures: bool,
        /// Impair a channel, as for `run`.
        #[arg(long, value_name = "CHANNEL:KEY=VALUE,...")]
        impair: Vec<String>,
    },
    /// Draw the figures of a recording again.
    Report { dir: PathBuf },
    /// Stability map: verdict and final error over T_b and a second parameter, PC off and on.
    Sweep(sweep_command::SweepArgs),
}

fn init_logging(verbose: u8) {
    let default = match verbose {
        0 => "info",
        1 => "debug",
        _ => "trace",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .init();
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    init_logging(cli.verbose);
    match run(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("launcher: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(command: Command) -> Result<ExitCode> {
    match command {
        Command::Sim {
            scenario,
            out,
            no_figures,
            impair,
        } => sim_command::sim(&scenario, &out, !no_figures, &impair),
        Command::Run {
            scenario,
            mode,
            out,
            prefix,
            no_figures,
            impair,
            trigger,
            plant,
            link_delay_ms,
            cpu,
            robot,
        } => {
            if robot.is_some() && plant != run_command::PlantSide::Bridge {
                anyhow::bail!(
                    "--robot needs --plant bridge (the robot takes the plant's place behind the bridge)"
                );
            }
            if let Some(ms) = link_delay_ms {
                if !(ms.is_finite() && (0.0..=1000.0).contains(&ms)) {
                    anyhow::bail!("--link-delay-ms must be within 0 and 1000, got {ms}");
                }
                // SAFETY: set before the run starts any thread; the nodes inherit it.
                unsafe { std::env::set_var(bridge::LINK_DELAY_ENV, ms.to_string()) };
            }
            run_command::run(&run_command::RunOptions {
                scenario: &scenario,
                mode,
                out: &out,
                prefix: &prefix,
                figures: !no_figures,
                impair: &impair,
                trigger,
                plant,
                robot,
                cpu: match mode {
                    launcher::node::Mode::Lockstep => cpu.or_else(launcher::node::last_allowed_cpu),
                    launcher::node::Mode::Realtime => None,
                },
            })
        }
        Command::Sweep(args) => {
            sweep_command::sweep(&args)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Report { dir } => {
            let written = report::render_run(&dir)?;
            for p in written {
                println!("{}", p.display());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
