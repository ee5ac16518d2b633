//! [`ZenohBus`]: the [`transport::Transport`] across hosts. One Zenoh peer session per end;
//! each end publishes every frame (messages, wake-ups, its goodbye) on one key of its own,
//! `sat/link/<side>`, and reads the other's. One key from one publisher keeps the frames in
//! the order sent, so a wake-up never overtakes the state it announces (lock-step depends on
//! it). Received frames are checked ([`crate::frame::decode`]) in Zenoh's receiving task and
//! land in bounded queues and event masks as the in-process bus keeps them; nothing here
//! blocks but a listener's wait and a send into a full link queue (lock-step: until there is
//! room; real time: at most 20 ms, then the frame is dropped; [`LinkConfig::lossless`]). Sending allocates one buffer per frame: this is for the 2 Hz
//! base link and its gateway, never a 1 kHz loop.

use crate::frame::{self, Kind};
use crate::link_stats::{Counts, Latency, LinkReport};
use crate::{LinkConfig, LinkError, Side};
use schedule::NodeId;
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::Ordering::Relaxed;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};
use transport::{Drain, Listen, Notify, Publish, Topic, Transport, TransportError, deadline};
use zenoh::Wait;
use zenoh::qos::CongestionControl;

const NODES: usize = NodeId::ALL.len();

/// A queue of one subscriber, typed behind the trait.
trait RawQueue: Send + Sync {
    fn push(&self, payload: &[u8]);
}

struct TypedQueue<T: Topic> {
    q: Mutex<(VecDeque<T>, usize)>,
}

impl<T: Topic> RawQueue for TypedQueue<T> {
    fn push(&self, payload: &[u8]) {
        let Some(v) = frame::message_from::<T>(payload) else {
            return;
        };
        if let Ok(mut q) = self.q.lock() {
            if q.0.len() == q.1 {
                q.0.pop_front();
            }
            q.0.push_back(v);
        }
    }
}

#[derive(Default)]
struct State {
    events: [u64; NODES],
    /// Frames received so far (a waiter sees anything new).
    activity: u64,
    peer_alive: bool,
    /// The peer said its ports are open ([`ZenohBus::ready`]).
    ready: bool,
    bye: bool,
    /// The peer's closing report, once sent.
    report: Option<Vec<u8>>,
    next_seq: Option<u64>,
    shared_clock: bool,
}

#[derive(Default)]
struct Shared {
    queues: Mutex<HashMap<u32, Vec<Arc<dyn RawQueue>>>>,
    state: Mutex<State>,
    changed: Condvar,
    counts: Counts,
    latency: Option<Latency>,
}

fn tx_err(what: &str, e: impl std::fmt::Display) -> TransportError {
    TransportError {
        via: "zenoh link",
        what: what.to_string(),
        detail: e.to_string(),
    }
}

impl Shared {
    fn lock_state(&self) -> Result<MutexGuard<'_, State>, TransportError> {
        self.state
            .lock()
            .map_err(|_| tx_err("state", "a lock was poisoned"))
    }

    /// One received frame: checked, counted, and only then routed.
    fn receive(&self, bytes: &[u8], now_ns: u64) {
        let f = match frame::decode(bytes) {
            Ok(f) => f,
            Err(r) => {
                self.counts.reject(r);
                return;
            }
        };
        self.counts.received.fetch_add(1, Relaxed);
        let Ok(mut st) = self.state.lock() else {
            return;
        };
        match st.next_seq {
            Some(n) if f.seq > n => {
                self.counts.lost.fetch_add(f.seq - n, Relaxed);
            }
            _ => {}
        }
        st.next_seq = Some(f.seq + 1);
        match f.kind {
            Kind::Message => {
                if st.shared_clock
                    && let Some(l) = &self.latency
                {
                    l.record(f.id, now_ns.saturating_sub(f.sent_ns));
                }
                let queues = self.queues.lock().ok();
                match queues.as_ref().and_then(|q| q.get(&f.id)) {
                    Some(list) if !list.is_empty() => list.iter().for_each(|q| q.push(f.payload)),
                    _ => {
                        self.counts.unrouted.fetch_add(1, Relaxed);
                    }
                }
            }
            Kind::Wake => {
                let id = frame::message_id(f.payload);
                st.events[f.id as usize] |= 1 << (id & 63);
            }
            Kind::Bye => st.bye = true,
            Kind::Ready => st.ready = true,
            Kind::Report => st.report = Some(f.payload.to_vec()),
        }
        st.activity += 1;
        drop(st);
        self.changed.notify_all();
    }

    /// The peer's liveliness token came (`alive`) or went; `same_kernel` from its boot id.
    fn peer(&self, alive: bool, same_kernel: bool) {
        let Ok(mut st) = self.state.lock() else {
            return;
        };
        if alive {
            self.counts.peer_joins.fetch_add(1, Relaxed);
            st.shared_clock = same_kernel;
            st.bye = false;
        } else {
            self.counts.peer_losses.fetch_add(1, Relaxed);
        }
        st.peer_alive = alive;
        st.activity += 1;
        drop(st);
        self.changed.notify_all();
    }
}

struct Sender {
    publisher: zenoh::pubsub::Publisher<'static>,
    seq: u64,
}

struct Inner {
    shared: Arc<Shared>,
    tx: Mutex<Sender>,
    side: Side,
    _sub: zenoh::pubsub::Subscriber<()>,
    _alive: zenoh::pubsub::Subscriber<()>,
    _token: zenoh::liveliness::LivelinessToken,
    session: zenoh::Session,
}

/// One end of the link (module doc). Clones share the session.
#[derive(Clone)]
pub struct ZenohBus {
    inner: Arc<Inner>,
}

/// This kernel's boot id: two ends with the same one read the same monotonic clock.
fn boot_id() -> String {
    std::fs::read_to_string("/proc/sys/kernel/random/boot_id")
        .map(|s| s.trim().replace('-', ""))
        .unwrap_or_else(|_| "unknown".into())
}

fn zerr(what: &str) -> impl Fn(zenoh::Error) -> LinkError + '_ {
    move |e| LinkError::Zenoh(format!("{what}: {e}"))
}

impl ZenohBus {
    /// Opens this end: the session on the configured endpoints, the reader of the peer's key,
    /// this end's liveliness token and the watch of the peer's.
    pub fn open(cfg: &LinkConfig) -> Result<ZenohBus, LinkError> {
        let session = zenoh::open(cfg.zenoh_config()?)
            .wait()
            .map_err(zerr("opening the session"))?;
        let shared = Arc::new(Shared {
            latency: Some(Latency::new()),
            ..Default::default()
        });
        let me = cfg.side.name();
        let peer = cfg.side.other().name();
        let s = shared.clone();
        let sub = session
            .declare_subscriber(format!("sat/link/{peer}"))
            .callback(move |sample| s.receive(&sample.payload().to_bytes(), deadline::now_ns()))
            .wait()
            .map_err(zerr("subscribing to the peer"))?;
        let boot = boot_id();
        let s = shared.clone();
        let mine = boot.clone();
        let alive = session
            .liveliness()
            .declare_subscriber(format!("sat/alive/{peer}/*"))
            .history(true)
            .callback(move |sample| {
                let same = sample.key_expr().as_str().ends_with(&mine);
                s.peer(sample.kind() == zenoh::sample::SampleKind::Put, same);
            })
            .wait()
            .map_err(zerr("watching the peer's liveliness"))?;
        let token = session
            .liveliness()
            .declare_token(format!("sat/alive/{me}/{boot}"))
            .wait()
            .map_err(zerr("declaring this end alive"))?;
        let publisher = session
            .declare_publisher(format!("sat/link/{me}"))
            .congestion_control(if cfg.lossless {
                CongestionControl::Block
            } else {
                CongestionControl::Drop
            })
            .express(true)
            .wait()
            .map_err(zerr("declaring the publisher"))?;
        Ok(ZenohBus {
            inner: Arc::new(Inner {
                shared,
                tx: Mutex::new(Sender { publisher, seq: 0 }),
                side: cfg.side,
                _sub: sub,
                _alive: alive,
                _token: token,
                session,
            }),
        })
    }

    pub fn side(&self) -> Side {
        self.inner.side
    }

    fn send_frame(&self, kind: Kind, id: u32, payload: &[u8]) -> Result<(), TransportError> {
        let mut tx = self
            .inner
            .tx
            .lock()
            .map_err(|_| tx_err("sender", "a lock was poisoned"))?;
        let mut buf = Vec::with_capacity(frame::HEADER_LEN + payload.len());
        frame::encode(&mut buf, kind, id, (tx.seq, deadline::now_ns()), payload);
        tx.seq += 1;
        tx.publisher
            .put(buf)
            .wait()
            .map_err(|e| tx_err("sending", e))
    }

    /// Sends raw bytes on this end's key, checked by nobody here: for tests of the receiving
    /// end's checks (a foreign or broken sender).
    pub fn send_raw(&self, bytes: Vec<u8>) -> Result<(), TransportError> {
        let tx = self
            .inner
            .tx
            .lock()
            .map_err(|_| tx_err("sender", "a lock was poisoned"))?;
        tx.publisher
            .put(bytes)
            .wait()
            .map_err(|e| tx_err("sending", e))
    }

    /// Tells the peer this end stops on purpose (the run ended), not a lost link.
    pub fn bye(&self) -> Result<(), TransportError> {
        self.send_frame(Kind::Bye, 0, &[])
    }

    /// Tells the peer this end's ports are open (after its subscribers are declared here).
    pub fn ready(&self) -> Result<(), TransportError> {
        self.send_frame(Kind::Ready, 0, &[])
    }

    /// Sends this end's closing report (JSON) to the peer.
    pub fn send_report(&self, json: &[u8]) -> Result<(), TransportError> {
        if json.len() > frame::MAX_REPORT {
            return Err(tx_err("report", "longer than a frame may carry"));
        }
        self.send_frame(Kind::Report, 0, json)
    }

    /// The peer's closing report, waited for up to `timeout`.
    pub fn wait_report(&self, timeout: Duration) -> Result<Option<Vec<u8>>, TransportError> {
        if !self.wait_for(timeout, |st| st.report.is_some())? {
            return Ok(None);
        }
        Ok(self.inner.shared.lock_state()?.report.take())
    }

    /// Whether the peer said goodbye since it last appeared.
    pub fn bye_received(&self) -> bool {
        self.inner.shared.lock_state().is_ok_and(|s| s.bye)
    }

    /// How often the peer was lost so far (a loss and its return may both fall between two
    /// looks at [`ZenohBus::peer_alive`]).
    pub fn peer_losses(&self) -> u64 {
        self.inner.shared.counts.peer_losses.load(Relaxed)
    }

    pub fn peer_alive(&self) -> bool {
        self.inner.shared.lock_state().is_ok_and(|s| s.peer_alive)
    }

    /// Waits until the peer is there, up to `timeout`; whether it is.
    pub fn wait_peer(&self, timeout: Duration) -> Result<bool, TransportError> {
        self.wait_for(timeout, |st| st.peer_alive)
    }

    /// Waits until the peer is there and said its ports are open, up to `timeout`.
    pub fn wait_peer_ready(&self, timeout: Duration) -> Result<bool, TransportError> {
        self.wait_for(timeout, |st| st.peer_alive && st.ready)
    }

    fn wait_for(
        &self,
        timeout: Duration,
        done: impl Fn(&State) -> bool,
    ) -> Result<bool, TransportError> {
        let until = Instant::now() + timeout;
        let mut st = self.inner.shared.lock_state()?;
        while !done(&st) {
            let now = Instant::now();
            if now >= until {
                return Ok(false);
            }
            st = self
                .inner
                .shared
                .changed
                .wait_timeout(st, until - now)
                .map_err(|_| tx_err("state", "a lock was poisoned"))?
                .0;
        }
        Ok(true)
    }

    /// Waits until something arrives after `seen` (a frame, the peer coming or going), up to
    /// `timeout`; the new count, to pass next time.
    pub fn wait_activity(&self, seen: u64, timeout: Duration) -> Result<u64, TransportError> {
        self.wait_for(timeout, |st| st.activity != seen)?;
        Ok(self.inner.shared.lock_state()?.activity)
    }

    /// Takes every pending wake-up, per node (bit masks of event ids).
    pub fn take_events(&self) -> Result<[u64; NODES], TransportError> {
        Ok(std::mem::take(&mut self.inner.shared.lock_state()?.events))
    }

    /// What this end received so far.
    pub fn report(&self) -> LinkReport {
        let sh = &self.inner.shared;
        let shared_clock = sh.lock_state().is_ok_and(|s| s.shared_clock);
        let latency = sh.latency.as_ref();
        match latency {
            Some(l) => crate::link_stats::report(&sh.counts, l, shared_clock),
            None => crate::link_stats::report(&sh.counts, &Latency::new(), false),
        }
    }

    /// Closes the session now (the peer sees this end go at once).
    pub fn close(&self) {
        let _ = self.inner.session.close().wait();
    }
}

pub struct ZenohPublisher<T: Topic> {
    bus: ZenohBus,
    _t: std::marker::PhantomData<T>,
}

pub struct ZenohSubscriber<T: Topic> {
    queue: Arc<TypedQueue<T>>,
}

pub struct ZenohNotifier {
    bus: ZenohBus,
    to: NodeId,
}

pub struct ZenohListener {
    bus: ZenohBus,
    me: NodeId,
}

impl<T: Topic> Publish<T> for ZenohPublisher<T> {
    fn send(&self, value: &T) -> Result<(), TransportError> {
        let id = frame::type_id(T::NAME);
        let bytes = frame::message_bytes(value)
            .ok_or_else(|| tx_err(T::NAME, "this topic does not cross the link"))?;
        self.bus.send_frame(Kind::Message, id, bytes)
    }
}

impl<T: Topic> Drain<T> for ZenohSubscriber<T> {
    fn drain(&self, f: impl FnMut(T)) -> Result<usize, TransportError> {
        let taken = std::mem::take(
            &mut self
                .queue
                .q
                .lock()
                .map_err(|_| tx_err(T::NAME, "a lock was poisoned"))?
                .0,
        );
        let n = taken.len();
        taken.into_iter().for_each(f);
        Ok(n)
    }
}

impl Notify for ZenohNotifier {
    fn notify_id(&self, id: usize) -> Result<(), TransportError> {
        let payload = (id as u32 & 63).to_le_bytes();
        self.bus.send_frame(Kind::Wake, self.to as u32, &payload)
    }
}

impl Listen for ZenohListener {
    fn wait_ids(&self, timeout: Duration) -> Result<u64, TransportError> {
        let sh = &self.bus.inner.shared;
        let until = Instant::now() + timeout;
        let mut st = sh.lock_state()?;
        loop {
            let ids = std::mem::take(&mut st.events[self.me as usize]);
            let now = Instant::now();
            if ids != 0 || now >= until {
                return Ok(ids);
            }
            st = sh
                .changed
                .wait_timeout(st, until - now)
                .map_err(|_| tx_err("listener", "a lock was poisoned"))?
                .0;
        }
    }
}

fn refuse<T: Topic>() -> Result<(), TransportError> {
    if frame::crosses::<T>() {
        return Ok(());
    }
    Err(tx_err(
        T::NAME,
        "this topic does not cross the link (only the four control messages do)",
    ))
}

impl Transport for ZenohBus {
    type Publisher<T: Topic> = ZenohPublisher<T>;
    type Subscriber<T: Topic> = ZenohSubscriber<T>;
    type Notifier = ZenohNotifier;
    type Listener = ZenohListener;

    fn publisher<T: Topic>(&self) -> Result<Self::Publisher<T>, TransportError> {
        refuse::<T>()?;
        Ok(ZenohPublisher {
            bus: self.clone(),
            _t: std::marker::PhantomData,
        })
    }

    fn subscriber_buffered<T: Topic>(
        &self,
        depth: usize,
    ) -> Result<Self::Subscriber<T>, TransportError> {
        refuse::<T>()?;
        let depth = depth.clamp(1, transport::MAX_BUFFER);
        let queue = Arc::new(TypedQueue::<T> {
            q: Mutex::new((VecDeque::with_capacity(depth), depth)),
        });
        self.inner
            .shared
            .queues
            .lock()
            .map_err(|_| tx_err(T::NAME, "a lock was poisoned"))?
            .entry(frame::type_id(T::NAME))
            .or_default()
            .push(queue.clone());
        Ok(ZenohSubscriber { queue })
    }

    fn notifier(&self, to: NodeId) -> Result<Self::Notifier, TransportError> {
        Ok(ZenohNotifier {
            bus: self.clone(),
            to,
        })
    }

    fn listener(&self, me: NodeId) -> Result<Self::Listener, TransportError> {
        Ok(ZenohListener {
            bus: self.clone(),
            me,
        })
    }
}
