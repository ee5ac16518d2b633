//! `--live`: what a run needs to know of the live view whether or not this build has it
//! (the `live` feature: Foxglove's WebSocket server and its tokio runtime, about 50 crates that
//! the quick start does not build; README, "Watching a run live"). The server itself is
//! [`crate::live::server`]; without the feature, [`LiveView`] is a type with no value and
//! `--live` is refused before a run starts anything.

use serde_json::Value;
use std::path::PathBuf;

/// The address `--live` binds without a value: the loopback only.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// Where the 3D panel finds the robot (any URI the server is asked for names the URDF).
pub const URDF_URL: &str = "package://satbot/robot.urdf";

/// What `--live` says in a build without the live view.
pub const NOT_BUILT: &str = "this launcher was built without the live view; build it with \
    `cargo build --release -p launcher -p plant --features launcher/live`";

#[cfg(feature = "live")]
pub use crate::live::server::LiveView;

/// The live view of a build without it: no value of it exists (`--live` is refused first).
#[cfg(not(feature = "live"))]
pub enum LiveView {}

#[cfg(not(feature = "live"))]
impl LiveView {
    /// Always the error [`NOT_BUILT`].
    pub fn start(
        _context: &std::sync::Arc<foxglove::Context>,
        addr: std::net::SocketAddr,
        _urdf: PathBuf,
        _cpus: Option<Vec<usize>>,
    ) -> anyhow::Result<Self> {
        anyhow::bail!("--live {addr}: {NOT_BUILT}")
    }

    pub fn addr(&self) -> std::net::SocketAddr {
        match *self {}
    }

    pub fn clients(&self) -> usize {
        match *self {}
    }

    pub fn wait_for_viewer(&mut self, _limit_s: f64) {
        match *self {}
    }

    pub fn note_threads(&mut self, _files: &sim::RunFiles) {
        match *self {}
    }

    pub fn stop(self) -> Value {
        match self {}
    }
}

/// The robot's URDF file of `setup` (its `robot`, beside the scenario file).
pub fn urdf_of(setup: &scenario::Setup) -> PathBuf {
    setup
        .path()
        .parent()
        .unwrap_or(std::path::Path::new("."))
        .join(&setup.file().robot)
}

/// The `live` entry of a run that was not live.
pub fn not_live() -> Value {
    Value::Null
}
