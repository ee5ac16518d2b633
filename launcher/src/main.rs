//! `launcher`: runs the paper's scenarios.
//!
//! * `launcher run SCENARIO --mode lockstep|realtime`: the four node processes over iceoryx2.
//! * `launcher sim SCENARIO [--out DIR]`: the deterministic multi-rate simulation in one process.
//! * `launcher report DIR`: redraws the figures of a recording.
//! * `launcher sweep SCENARIO`: a stability map over `T_b` and the base damping or a delay.

mod run_command;
mod sim_command;
mod sweep_command;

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
    Run {
        scenario: PathBuf,
        #[arg(long, value_enum, default_value = "lockstep")]
        mode: launcher::node::Mode,
        /// Output folder; default a fresh `out/<scenario>-<UTC time>/`. A folder that holds
        /// an earlier run is refused unless --force.
        #[arg(long)]
        out: Option<PathBuf>,
        /// With --out: remove the files of an earlier run in that folder first (only the
        /// files this tool writes).
        #[arg(long)]
        force: bool,
        /// Simulated time (s) in place of the scenario's `duration_s`.
        #[arg(long)]
        duration: Option<f64>,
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
        /// Real time only: what starts the arm's and the observer's periods, the plant's event
        /// as it publishes a state (the default: measured to meet the latency targets, README
        /// "The multi-process stack"), or their own deadlines (free-running).
        #[arg(long, value_enum)]
        trigger: Option<launcher::node::Trigger>,
        /// Lock-step only: the CPU all nodes run on (default: the last one this process may
        /// use; their periods hand over one to the next, and same-CPU wake-ups are the cheap
        /// ones).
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
        /// Real time: no real-time scheduling (the default scheduler, no memory locking, no
        /// CPU placement). By default every loop gets SCHED_FIFO at a rate-monotonic priority
        /// and mlockall where permitted (README, "Real-time scheduling").
        #[arg(long, conflicts_with = "rt_priority")]
        no_rt: bool,
        /// Real time: SCHED_FIFO at this one priority (1-99) for every loop instead of the
        /// rate-monotonic ones (ros2_control's default is 50); for comparison.
        #[arg(long, value_parser = clap::value_parser!(i32).range(1..=99))]
        rt_priority: Option<i32>,
        /// Real time: where the loops run (with real-time scheduling on).
        #[arg(long, value_enum, default_value = "fast-last")]
        placement: launcher::rt_sched::Placement,
        /// With --plant bridge: an external robot at this address (it receives the commands
        /// there and sends its states from there) instead of the emulator; overrides the
        /// scenario's `bridge.hardware_addr`.
        #[arg(long, value_name = "ADDR:PORT")]
        robot: Option<std::net::SocketAddr>,
    },
    /// Run a scenario in one process on virtual time (same schedule as the nodes).
    Sim {
        scenario: PathBuf,
        /// Output folder for the recording, summary.json and the figures; default a fresh
        /// `out/<scenario>-<UTC time>/`. A folder that holds an earlier run is refused unless
        /// --force.
        #[arg(long)]
        out: Option<PathBuf>,
        /// With --out: remove the files of an earlier run in that folder first (only the
        /// files this tool writes).
        #[arg(long)]
        force: bool,
        /// Simulated time (s) in place of the scenario's `duration_s`.
        #[arg(long)]
        duration: Option<f64>,
        /// Skip drawing the figures.
        #[arg(long)]
        no_figures: bool,
        /// Impair a channel, as for `run`.
        #[arg(long, value_name = "CHANNEL:KEY=VALUE,...")]
        impair: Vec<String>,
    },
    /// Draw the figures of a recording again.
    Report { dir: PathBuf },
    /// Stability map: verdict and worst settled error over T_b and a second parameter, PC off and
    /// on (at most 4096 cells per map; Ctrl-C writes what is done).
    Sweep(sweep_command::SweepArgs),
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
        Command::Sim {
            scenario,
            out,
            force,
            duration,
            no_figures,
            impair,
        } => sim_command::sim(&sim_command::SimOptions {
            scenario: &scenario,
            out: out.as_deref(),
            force,
            figures: !no_figures,
            overrides: scenario::Overrides {
                impair,
                duration_s: duration,
            },
        }),
        Command::Run {
            scenario,
            mode,
            out,
            force,
            duration,
            prefix,
            no_figures,
            impair,
            trigger,
            plant,
            link_delay_ms,
            cpu,
            no_rt,
            rt_priority,
            placement,
            robot,
        } => {
            use launcher::node::{Mode, Trigger};
            if robot.is_some() && plant != run_command::PlantSide::Bridge {
                return Err(usage(
                    "--robot needs --plant bridge (the robot takes the plant's place behind the bridge)"
                        .into(),
                ));
            }
            if let Some(ms) = link_delay_ms {
                if plant != run_command::PlantSide::Bridge {
                    return Err(usage(
                        "--link-delay-ms: delays the hardware bridge's link; only with --plant bridge"
                            .into(),
                    ));
                }
                if !(ms.is_finite() && (0.0..=1000.0).contains(&ms)) {
                    return Err(usage(format!(
                        "--link-delay-ms must be within 0 and 1000, got {ms}"
                    )));
                }
                // SAFETY: set before the run starts any thread; the nodes inherit it.
                unsafe { std::env::set_var(bridge::LINK_DELAY_ENV, ms.to_string()) };
            }
            if mode == Mode::Lockstep && trigger == Some(Trigger::State) {
                return Err(usage(
                    "--trigger state: real time only (in lock-step the plant wakes every node); \
                     use --mode realtime"
                        .into(),
                ));
            }
            if let Some(c) = cpu {
                if mode != Mode::Lockstep {
                    return Err(usage(
                        "--cpu: lock-step only (real-time nodes run where the system puts them)"
                            .into(),
                    ));
                }
                if !launcher::rt_sched::allowed_cpus().contains(&c) {
                    return Err(usage(format!(
                        "--cpu {c}: not a CPU this process may run on (allowed: {})",
                        launcher::rt_sched::allowed_cpus()
                            .iter()
                            .map(|c| c.to_string())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )));
                }
            }
            run_command::run(&run_command::RunOptions {
                scenario: &scenario,
                mode,
                out: out.as_deref(),
                force,
                prefix: &prefix,
                figures: !no_figures,
                overrides: scenario::Overrides {
                    impair,
                    duration_s: duration,
                },
                trigger: trigger.unwrap_or(Trigger::State),
                plant,
                link_delay_ms,
                rt: match (no_rt, rt_priority) {
                    (true, _) => launcher::rt_sched::Policy::Off,
                    (false, Some(p)) => launcher::rt_sched::Policy::Uniform(p),
                    (false, None) => launcher::rt_sched::Policy::RateMonotonic,
                },
                placement,
                robot,
                cpu: match mode {
                    Mode::Lockstep => cpu.or_else(launcher::node::last_allowed_cpu),
                    Mode::Realtime => None,
                },
            })
        }
        Command::Sweep(args) => sweep_command::sweep(&args),
        Command::Report { dir } => report_command(&dir),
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
    let written = report::render_run_titled(dir, &title)?;
    for p in written {
        println!("{}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}
