//! `--live` (feature `live`): Foxglove's WebSocket server on the recording's channels, so that a viewer (the
//! Foxglove app, "Open connection", `ws://ADDR:PORT`) sees a run as it goes.
//!
//! The server joins the [`foxglove::Context`] the recorder's writer thread logs into (see
//! `sim::McapRecorder`): the same channels, schemas and bytes as the file. It runs on a tokio
//! runtime of one worker thread of its own, bound to the loopback on a port of its own; the
//! viewer connects to [`crate::live::proxy`] on the `--live` address, whose bounded queue per
//! viewer ([`OUTBOX_MESSAGES`]) drops the oldest message data of a slow or stalled viewer and
//! counts it by channel (`summary.json`'s `live.dropped`). The SDK's own outbox in front of
//! the proxy is [`SERVER_BACKLOG`] messages, which the proxy empties as they come, so that
//! the SDK (which drops without counting) does not drop while the proxy runs; at the end the
//! server is stopped only once every viewer's connection has had the last message of each of
//! its channels ([`LastLogged`]; the SDK discards its outbox when it stops), else the count is
//! not complete and `live.dropped` is null. Logging never
//! blocks the writer: the SDK only queues. Every thread here (server and proxy) runs on the
//! default scheduler, on the CPUs the 1 kHz loops do not use ([`crate::background_threads`]).
//!
//! The robot's URDF is served as an asset (the server's `fetchAsset` capability): the 3D
//! panel's URDF layer loads it from [`crate::live::view::URDF_URL`].

use crate::live::proxy::{Proxy, lock};
use anyhow::{Context as _, Result};
use foxglove::websocket::Capability;
use foxglove::{
    Context, FoxgloveError, Metadata, RawChannel, Sink, SinkId, WebSocketServer,
    WebSocketServerHandle,
};
use serde_json::{Value, json};
use std::collections::HashMap;
use std::net::{Ipv4Addr, SocketAddr, TcpListener};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Message-data frames queued per viewer before the oldest are dropped (and counted): about
/// 0.6 s of the 1 kHz recording (seven channels), more when paced slower.
pub const OUTBOX_MESSAGES: usize = 4096;

/// The SDK's outbox per connection (to the proxy, on the loopback): about 2.5 min of the
/// stream, which the proxy's reader empties as it comes; it grows only while that thread is
/// held up, and drops (uncounted) only if it were held up that long.
pub const SERVER_BACKLOG: usize = 1 << 20;

/// The threads whose scheduling `summary.json` reports: the server's, the proxy's, the writer's.
const THREADS: [&str; 2] = ["live", "mcap-writer"];

/// A sink of the context that notes the log time of each channel's latest message, so that
/// the end can wait for the viewers' connections to have had it; and gives the viewers the
/// server's clock (the `time` capability): the simulated time, broadcast as each period's
/// first message is logged. A viewer stamps a message with the latest time it has had (Lichtblick
/// and Foxglove do; without the capability they stamp it with the browser's wall clock), so
/// the live plots run on the file's time axis. The SDK sends time on its control queue and data
/// on another, so a message may be stamped with the period before its own.
struct LastLogged {
    id: SinkId,
    last: Mutex<HashMap<u64, u64>>,
    /// The server, once started (its time broadcast); taken by [`LiveView::stop`].
    server: Mutex<Option<WebSocketServerHandle>>,
    /// The last time broadcast, plus one (0: none yet).
    clock: AtomicU64,
}

impl Sink for LastLogged {
    fn id(&self) -> SinkId {
        self.id
    }

    fn log(
        &self,
        channel: &RawChannel,
        _msg: &[u8],
        metadata: &Metadata,
    ) -> Result<(), FoxgloveError> {
        let t = metadata.log_time;
        {
            let mut last = lock(&self.last);
            last.insert(u64::from(channel.id()), t);
        }
        if self.clock.fetch_max(t.saturating_add(1), Ordering::Relaxed) <= t
            && let Some(server) = lock(&self.server).as_ref()
        {
            server.broadcast_time(t);
        }
        Ok(())
    }
}

/// Counts the viewers' subscriptions as the SDK's server takes them (`on_subscribe` comes
/// after the subscription is in place: a message logged from then on goes to that viewer), so
/// that `--live-wait` can start the run once a viewer is there to see its first period.
#[derive(Default)]
struct Subscriptions {
    count: Mutex<u64>,
    changed: std::sync::Condvar,
}

impl foxglove::websocket::ServerListener for Subscriptions {
    fn on_subscribe(
        &self,
        _client: foxglove::websocket::Client,
        _channel: foxglove::websocket::ChannelView,
    ) {
        *lock(&self.count) += 1;
        self.changed.notify_all();
    }
}

/// What `--live-wait` did, for `summary.json`'s `live.wait`.
struct Waited {
    limit_s: f64,
    waited_s: f64,
    viewer: bool,
}

/// How long the end waits for the viewers' connections to have had the stream's last messages.
const FLUSH_LIMIT: Duration = Duration::from_secs(2);

/// A running server; [`LiveView::stop`] ends it.
pub struct LiveView {
    context: Arc<Context>,
    /// Holds the server too (its clock).
    last: Arc<LastLogged>,
    runtime: Option<tokio::runtime::Runtime>,
    proxy: Proxy,
    addr: SocketAddr,
    threads: Option<Value>,
    writer_waits: Option<u64>,
    subscriptions: Arc<Subscriptions>,
    /// `--live-wait`: what the wait for the first viewer did (None: no wait asked).
    waited: Option<Waited>,
}

impl LiveView {
    /// Binds `addr` (port 0: any free port) and serves the channels of `context`, and the
    /// URDF at `urdf`; its threads on the default scheduler and on `cpus` (None: anywhere).
    pub fn start(
        context: &Arc<Context>,
        addr: SocketAddr,
        urdf: PathBuf,
        cpus: Option<Vec<usize>>,
    ) -> Result<Self> {
        let listener = TcpListener::bind(addr)
            .with_context(|| format!("--live {addr}: cannot listen on this address"))?;
        let addr = listener.local_addr().context("--live: the bound address")?;
        let placed = cpus.clone();
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("live-view")
            .on_thread_start(move || {
                crate::background_threads::place_calling_thread(placed.as_deref());
            })
            .enable_all()
            .build()
            .context("--live: starting the server's thread")?;
        let subscriptions = Arc::new(Subscriptions::default());
        let server = WebSocketServer::new()
            .name("satbot")
            .listener(subscriptions.clone())
            .capabilities([Capability::Time])
            .context(context)
            .bind(Ipv4Addr::LOCALHOST.to_string(), 0)
            .message_backlog_size(SERVER_BACKLOG)
            .tokio_runtime(runtime.handle())
            .fetch_asset_handler_blocking_fn(move |_client, uri| {
                tracing::debug!(%uri, "live view: URDF asked for");
                std::fs::read(&urdf).map_err(|e| format!("{}: {e}", urdf.display()))
            })
            .start_blocking()
            .with_context(|| format!("--live {addr}: cannot start the WebSocket server"))?;
        let upstream = SocketAddr::new(Ipv4Addr::LOCALHOST.into(), server.port());
        let proxy = Proxy::start(listener, upstream, OUTBOX_MESSAGES, cpus)
            .with_context(|| format!("--live {addr}: cannot start the viewers' queue"))?;
        let last = Arc::new(LastLogged {
            id: SinkId::next(),
            last: Mutex::new(HashMap::new()),
            server: Mutex::new(Some(server)),
            clock: AtomicU64::new(0),
        });
        context.add_sink(last.clone());
        Ok(Self {
            context: context.clone(),
            last,
            runtime: Some(runtime),
            proxy,
            addr,
            threads: None,
            writer_waits: None,
            subscriptions,
            waited: None,
        })
    }

    /// `--live-wait`: blocks until a viewer has subscribed to a channel, or `limit_s` has
    /// passed (then warns that the run goes unwatched); says both in the log. Call before
    /// the run's first period: the channels are advertised already, and a subscription the
    /// server has taken gets every message logged after it.
    pub fn wait_for_viewer(&mut self, limit_s: f64) {
        let limit = Duration::from_secs_f64(limit_s);
        tracing::info!(
            "waiting up to {limit_s} s for a viewer at ws://{} (Foxglove: Open connection)",
            self.addr
        );
        let t0 = std::time::Instant::now();
        let mut n = lock(&self.subscriptions.count);
        while *n == 0 {
            let Some(left) = limit.checked_sub(t0.elapsed()) else {
                break;
            };
            if left.is_zero() || crate::signals::stopped() {
                break;
            }
            // Woken by a subscription; at most every 0.1 s to see a stop signal.
            n = self
                .subscriptions
                .changed
                .wait_timeout(n, left.min(Duration::from_millis(100)))
                .map_or_else(|e| e.into_inner().0, |r| r.0);
        }
        let viewer = *n > 0;
        drop(n);
        let waited_s = t0.elapsed().as_secs_f64();
        if viewer {
            tracing::info!("a viewer subscribed after {waited_s:.2} s; starting the run");
        } else {
            tracing::warn!("no viewer subscribed within {limit_s} s; the run starts unwatched");
        }
        self.waited = Some(Waited {
            limit_s,
            waited_s,
            viewer,
        });
    }

    /// The address it listens on (with the port it got).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Viewers connected now.
    pub fn clients(&self) -> usize {
        self.proxy.clients()
    }

    /// Notes how the kernel schedules the live view's threads and the MCAP writer's, and how
    /// often the run waited for the writer (call while the writer still runs: before
    /// `RunFiles::finish_mcap`).
    pub fn note_threads(&mut self, files: &sim::RunFiles) {
        self.threads = Some(crate::background_threads::report(&THREADS));
        self.writer_waits = files.mcap_writer_waits();
    }

    /// Stops the server, lets the viewers take what is queued for them (at most
    /// [`crate::live::proxy::DRAIN`]) and says what it did, for `summary.json`'s `live`.
    pub fn stop(mut self) -> Value {
        let threads = self
            .threads
            .take()
            .unwrap_or_else(|| crate::background_threads::report(&THREADS));
        let last = lock(&self.last.last).clone();
        let complete = self.proxy.wait_delivered(&last, FLUSH_LIMIT);
        self.context.remove_sink(self.last.id);
        let server = lock(&self.last.server).take();
        if let Some(server) = server {
            let _ = server.stop();
        }
        if let Some(rt) = self.runtime.take() {
            rt.shutdown_timeout(Duration::from_secs(1));
        }
        let tally = self.proxy.stop();
        json!({
            "address": self.addr.to_string(),
            "clients": tally.clients,
            "max_clients": tally.max_clients,
            "outbox_messages": OUTBOX_MESSAGES,
            // Message-data frames handed to the viewers' connections, and those a viewer did
            // not get (its queue full, or not taken within the drain at the end), by topic,
            // summed over the viewers; counted by the proxy (live/proxy.rs). Null when the
            // SDK may have discarded the stream's last messages uncounted (not complete).
            "delivered": tally.delivered,
            "dropped": complete.then(|| tally.dropped.values().sum::<u64>()),
            "dropped_by_channel": tally.dropped,
            "dropped_counted": complete,
            "viewers": tally
                .viewers
                .iter()
                .map(|(delivered, dropped)| json!({ "delivered": delivered, "dropped": dropped }))
                .collect::<Vec<_>>(),
            "threads": threads,
            // Hand-overs of 128 periods at which the run's loop found the writer behind and
            // waited for it (the one way a viewer could reach the loop): 0 is the claim.
            "writer_waits": self.writer_waits,
            // `--live-wait`: how long the run waited before its first period for a viewer to
            // subscribe, and whether one had (null: no wait was asked).
            "wait": self.waited.as_ref().map(|w| json!({
                "limit_s": w.limit_s,
                "waited_s": w.waited_s,
                "viewer_at_first_period": w.viewer,
            })),
        })
    }
}
