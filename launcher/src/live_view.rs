//! `--live`: Foxglove's WebSocket server on the recording's channels, so that a viewer (the
//! Foxglove app, "Open connection", `ws://ADDR:PORT`) sees a run as it goes.
//!
//! The server joins the [`foxglove::Context`] the recorder's writer thread logs into (see
//! `sim::McapRecorder`): the same channels, schemas and bytes as the file. It runs on a tokio
//! runtime of one worker thread of its own, off the control thread and off the nodes. Logging
//! to it never blocks the writer: each client has a bounded outbox ([`OUTBOX_MESSAGES`]); when
//! a slow or stalled viewer lets it fill, the SDK drops the oldest messages (it does not count
//! them: `summary.json` says so, `live.dropped` is null).
//!
//! The robot's URDF is served as an asset (the server's `fetchAsset` capability): the 3D
//! panel's URDF layer loads it from [`URDF_URL`].

use anyhow::{Context as _, Result};
use foxglove::{Context, WebSocketServer, WebSocketServerHandle};
use serde_json::{Value, json};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;

/// The address `--live` binds without a value: the loopback only.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// Messages queued per client before the oldest are dropped: about 0.17 s of the 1 kHz
/// recording (six channels), or 3.4 s at the viewer's own pace when paced.
pub const OUTBOX_MESSAGES: usize = 1024;

/// Where the 3D panel finds the robot (any URI the server is asked for names the URDF).
pub const URDF_URL: &str = "package://satbot/robot.urdf";

/// A running server; [`LiveView::stop`] ends it.
pub struct LiveView {
    server: WebSocketServerHandle,
    runtime: Option<tokio::runtime::Runtime>,
    addr: SocketAddr,
    max_clients: usize,
}

impl LiveView {
    /// Binds `addr` (port 0: any free port) and serves the channels of `context`, and the
    /// URDF at `urdf`.
    pub fn start(context: &Arc<Context>, addr: SocketAddr, urdf: PathBuf) -> Result<Self> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("live-view")
            .enable_all()
            .build()
            .context("--live: starting the server's thread")?;
        let server = WebSocketServer::new()
            .name("satbot")
            .context(context)
            .bind(addr.ip().to_string(), addr.port())
            .message_backlog_size(OUTBOX_MESSAGES)
            .tokio_runtime(runtime.handle())
            .fetch_asset_handler_blocking_fn(move |_client, uri| {
                tracing::debug!(%uri, "live view: URDF asked for");
                std::fs::read(&urdf).map_err(|e| format!("{}: {e}", urdf.display()))
            })
            .start_blocking()
            .with_context(|| format!("--live {addr}: cannot start the WebSocket server"))?;
        let addr = SocketAddr::new(addr.ip(), server.port());
        Ok(Self {
            server,
            runtime: Some(runtime),
            addr,
            max_clients: 0,
        })
    }

    /// The address it listens on (with the port it got).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Notes how many viewers are connected now (the summary keeps the most).
    pub fn sample_clients(&mut self) {
        self.max_clients = self.max_clients.max(self.server.client_count());
    }

    /// Stops the server and says what it did, for `summary.json`'s `live`.
    pub fn stop(mut self) -> Value {
        self.sample_clients();
        let report = json!({
            "address": self.addr.to_string(),
            "max_clients": self.max_clients,
            "outbox_messages": OUTBOX_MESSAGES,
            // foxglove 0.30 drops the oldest messages of a full client outbox without
            // counting them: not measured.
            "dropped": null,
            "dropped_counted": false,
        });
        let _ = self.server.stop();
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_timeout(std::time::Duration::from_secs(1));
        }
        report
    }
}

/// The `live` entry of a run that was not live.
pub fn not_live() -> Value {
    Value::Null
}
