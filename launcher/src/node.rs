//! The common shell of a node process.

use anyhow::{Context, Result};
use clap::{Parser, ValueEnum};
use scenario::Setup;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// How time passes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    /// The plant drives virtual time; every node sleeps until the node before it in the period
    /// wakes it. Same schedule as `launcher sim`, same numbers.
    Lockstep,
    /// Every node runs on absolute deadlines of the monotonic clock; only time synchronises them.
    Realtime,
}

#[derive(Parser, Debug)]
pub struct NodeArgs {
    /// The scenario file (all four nodes read the same one).
    #[arg(long)]
    pub scenario: PathBuf,
    #[arg(long, value_enum, default_value = "lockstep")]
    pub mode: Mode,
    /// iceoryx2 resource prefix of the run (keeps runs and tests apart).
    #[arg(long, default_value = "sat_")]
    pub prefix: String,
    /// Output folder (the plant writes the recording there).
    #[arg(long, default_value = "out/run")]
    pub out: PathBuf,
}

/// A node's start: arguments, logging, the scenario, and the stop flag that SIGINT and SIGTERM
/// raise.
pub struct NodeShell {
    pub args: NodeArgs,
    pub setup: Setup,
    stop: Arc<AtomicBool>,
}

/// How long a lock-step node waits for its wake-up before it checks the stop flag again.
pub const POLL: Duration = Duration::from_millis(100);

impl NodeShell {
    pub fn start(name: &str) -> Result<NodeShell> {
        let args = NodeArgs::parse();
        let filter = tracing_subscriber::EnvFilter::try_from_default_env()
            .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
        tracing_subscriber::fmt()
            .with_env_filter(filter)
            .with_writer(std::io::stderr)
            .with_target(false)
            .init();
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
            .context("installing the SIGINT/SIGTERM handler")?;
        let setup = Setup::load(&args.scenario)?;
        tracing::debug!(node = name, "scenario loaded");
        Ok(NodeShell { args, setup, stop })
    }

    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Tells the launcher this node's ports are open.
    pub fn ready(&self, name: &str) {
        println!("ready {name}");
    }
}
