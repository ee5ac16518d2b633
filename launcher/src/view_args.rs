//! The flags for watching a run: `--live [ADDR:PORT]` (the Foxglove WebSocket server),
//! `--live-wait SECONDS` (its first viewer awaited) and `--pace FACTOR` (simulated time paced
//! to wall time).

use runtime::live::view::DEFAULT_ADDR;
use runtime::usage::UsageError;
use std::net::SocketAddr;

#[derive(Clone, Debug, clap::Args)]
pub struct ViewArgs {
    /// Serve the run live to Foxglove over WebSocket (Foxglove: "Open connection",
    /// ws://ADDR:PORT); default 127.0.0.1:8765, the loopback only; port 0 picks a free port.
    /// A slow viewer loses messages, never slows the run.
    #[arg(long, value_name = "ADDR:PORT", num_args = 0..=1, default_missing_value = DEFAULT_ADDR)]
    pub live: Option<String>,
    /// Pace simulated time to wall time so a person can watch: 1.0 real time, 0.5 half speed.
    #[arg(long, value_name = "FACTOR", allow_negative_numbers = true)]
    pub pace: Option<f64>,
    #[command(flatten)]
    pub wait: LiveWaitArg,
}

/// `--live-wait`, shared by `launcher sim` and `launcher run`.
#[derive(Clone, Debug, clap::Args)]
pub struct LiveWaitArg {
    /// With --live: start the run's first period only once a viewer has connected and
    /// subscribed to a channel, or after SECONDS (then it runs unwatched, with a warning), so
    /// that the viewer sees the run from its start.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub live_wait: Option<f64>,
}

impl LiveWaitArg {
    /// The wait in seconds, or a usage error naming the flag: it needs `--live` (`live`), and
    /// a positive, finite number.
    pub fn check(&self, live: bool) -> Result<Option<f64>, UsageError> {
        let Some(w) = self.live_wait else {
            return Ok(None);
        };
        if !live {
            return Err(UsageError(format!(
                "--live-wait {w}: waits for a live viewer; only with --live"
            )));
        }
        if !(w.is_finite() && w > 0.0) {
            return Err(UsageError(format!(
                "--live-wait {w}: the wait must be a positive number of seconds"
            )));
        }
        Ok(Some(w))
    }
}

/// A `--live` value: an address ADDR:PORT this host can listen on now (checked by binding it
/// and letting it go, so that a taken port is refused before the run starts anything).
pub fn parse_live(a: &str) -> Result<SocketAddr, UsageError> {
    if !cfg!(feature = "live") {
        return Err(UsageError(format!(
            "--live {a}: {}",
            runtime::live::view::NOT_BUILT
        )));
    }
    let addr = a.parse::<SocketAddr>().map_err(|e| {
        UsageError(format!(
            "--live {a}: not an address ADDR:PORT such as {DEFAULT_ADDR} ({e})"
        ))
    })?;
    std::net::TcpListener::bind(addr)
        .map_err(|e| UsageError(format!("--live {a}: cannot listen on this address ({e})")))?;
    Ok(addr)
}

/// What the flags asked for, checked.
pub struct View {
    pub live: Option<SocketAddr>,
    pub pace: Option<f64>,
    /// `--live-wait` (s).
    pub live_wait: Option<f64>,
}

impl ViewArgs {
    /// The address and the factor, or a usage error naming the flag.
    pub fn check(&self) -> Result<View, UsageError> {
        let live_wait = self.wait.check(self.live.is_some())?;
        let live = self.live.as_deref().map(parse_live).transpose()?;
        if let Some(p) = self.pace
            && !(p.is_finite() && p > 0.0)
        {
            return Err(UsageError(format!(
                "--pace {p}: the factor must be a positive number (1.0: real time)"
            )));
        }
        Ok(View {
            live,
            pace: self.pace,
            live_wait,
        })
    }
}
