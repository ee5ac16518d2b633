//! The live view's queue of our own, in front of Foxglove's WebSocket server, so that what a
//! slow viewer loses is counted.
//!
//! foxglove 0.30 drops the oldest messages of a full client outbox and tells no one
//! (`send_lossy`'s count is discarded). So the viewer does not talk to the SDK's server: it
//! connects to this proxy, on the `--live` address, and the proxy connects to the server on
//! the loopback for it. Per viewer, three threads: one reads the server's frames as fast as
//! they come into a bounded queue ([`Proxy::start`]'s `capacity` message-data frames; the
//! server's own outbox is made large enough never to fill while it does, see
//! [`crate::live::view`]); one writes the queue to the viewer at the viewer's pace; one passes
//! the viewer's requests to the server. When the queue is full, the oldest message-data frame
//! is dropped and counted against its channel (the viewer's subscription, read from its
//! `subscribe` request, names the channel the server advertised). Time frames (the server's
//! clock, which is the simulated time) take room in the queue too and go oldest first,
//! uncounted. Other frames (advertise, status, the URDF) are never dropped. At the end, what a stalled viewer has still not taken
//! after [`DRAIN`] is counted as dropped too.
//!
//! The bytes pass unchanged (the handshake, the frames): the viewer speaks to the SDK's server.

use std::collections::{BTreeMap, HashMap, VecDeque};
use std::io::{Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a viewer still gets, once the server has stopped, to take what its queue holds.
pub const DRAIN: Duration = Duration::from_millis(250);
/// Viewers served at once (three threads each); more are refused.
pub const MAX_VIEWERS: usize = 8;
/// The most of a viewer's request the proxy holds to read it (bytes).
const MAX_REQUEST: usize = 1 << 20;
/// How often a blocked socket operation looks at the stop flag.
const TICK: Duration = Duration::from_millis(100);

/// A mutex's guard, also after a thread panicked holding it (the data are counts and queues).
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// One WebSocket frame's header (RFC 6455, 5.2).
struct Header {
    /// Its length (where the payload starts).
    at: usize,
    len: usize,
    fin: bool,
    opcode: u8,
    mask: Option<[u8; 4]>,
}

/// The header at the start of `b`; `None` until `b` holds all of it.
fn frame_header(b: &[u8]) -> Option<Header> {
    let (b0, b1) = (*b.first()?, *b.get(1)?);
    let (len, mut at) = match b1 & 0x7f {
        126 => (
            u16::from_be_bytes(b.get(2..4)?.try_into().ok()?) as usize,
            4,
        ),
        127 => (
            u64::from_be_bytes(b.get(2..10)?.try_into().ok()?) as usize,
            10,
        ),
        n => (n as usize, 2),
    };
    let mask = if b1 & 0x80 != 0 {
        let m: [u8; 4] = b.get(at..at + 4)?.try_into().ok()?;
        at += 4;
        Some(m)
    } else {
        None
    };
    Some(Header {
        at,
        len,
        fin: b0 & 0x80 != 0,
        opcode: b0 & 0x0f,
        mask,
    })
}

/// A whole frame at the start of `b`: its length, opcode, FIN and payload (unmasked).
fn next_frame(b: &[u8]) -> Option<(usize, u8, bool, Vec<u8>)> {
    let h = frame_header(b)?;
    let end = h.at.checked_add(h.len)?;
    let mut p = b.get(h.at..end)?.to_vec();
    if let Some(m) = h.mask {
        p.iter_mut().enumerate().for_each(|(i, x)| *x ^= m[i % 4]);
    }
    Some((end, h.opcode, h.fin, p))
}

/// A frame on its way to the viewer; `sub`: the subscription of a message-data frame (the
/// only kind that may be dropped).
struct Frame {
    bytes: Vec<u8>,
    /// A message-data frame's subscription.
    sub: Option<u32>,
    /// A time frame (the server's clock, the simulated time; binary opcode 2).
    time: bool,
}

impl Frame {
    /// Whether a full queue may drop it: message data (counted) and time (not counted: it is
    /// no channel's message, and the next one supersedes it; a thousand a second would
    /// otherwise pile up without bound behind a stalled viewer).
    fn droppable(&self) -> bool {
        self.sub.is_some() || self.time
    }
}

#[derive(Default)]
struct Queue {
    frames: VecDeque<Frame>,
    /// Droppable frames queued (message data and time).
    data: usize,
    /// The server's side has ended: nothing more comes.
    closed: bool,
    dropped: HashMap<u32, u64>,
    delivered: u64,
}

/// What one viewer's connection knows: its queue, and the names behind its subscriptions.
#[derive(Default)]
struct Client {
    queue: Mutex<Queue>,
    ready: Condvar,
    /// Channel id -> topic (the server's `advertise`); subscription id -> channel id (the
    /// viewer's `subscribe`).
    topics: Mutex<(HashMap<u64, String>, HashMap<u32, u64>)>,
    seen: Mutex<Seen>,
}

/// What of the stream reached a viewer's connection: per channel the latest log time, the
/// subscriptions still on, and the log time of its first message-data frame.
#[derive(Default)]
struct Seen {
    last: HashMap<u64, u64>,
    active: HashMap<u32, u64>,
    first: Option<u64>,
}

impl Client {
    fn note_seen(&self, sub: u32, t: u64) {
        let ch = lock(&self.topics).1.get(&sub).copied();
        let mut s = lock(&self.seen);
        s.first.get_or_insert(t);
        if let Some(ch) = ch {
            let e = s.last.entry(ch).or_insert(t);
            *e = (*e).max(t);
        }
    }

    /// Whether, of every channel subscribed, the message logged last (`last`) has come (or
    /// came before the viewer's first message: nothing of it was owed), or the connection
    /// has ended.
    fn has_all(&self, last: &HashMap<u64, u64>) -> bool {
        if lock(&self.queue).closed {
            return true;
        }
        let s = lock(&self.seen);
        s.active.values().all(|ch| match last.get(ch) {
            None => true,
            Some(&want) => {
                s.last.get(ch).is_some_and(|&t| t >= want) || s.first.is_some_and(|f| f > want)
            }
        })
    }
}

/// What every viewer's connection adds to.
struct Shared {
    upstream: SocketAddr,
    capacity: usize,
    cpus: Option<Vec<usize>>,
    stop: AtomicBool,
    clients_now: AtomicUsize,
    clients_max: AtomicUsize,
    clients_total: AtomicUsize,
    delivered: AtomicU64,
    /// The viewers' connections (until the proxy stops).
    clients: Mutex<Vec<Arc<Client>>>,
    dropped: Mutex<BTreeMap<String, u64>>,
    /// Per viewer, in the order they connected: (delivered, dropped).
    viewers: Mutex<BTreeMap<usize, (u64, u64)>>,
    threads: Mutex<Vec<JoinHandle<()>>>,
}

/// The listening proxy; [`Proxy::stop`] ends it.
pub struct Proxy {
    shared: Arc<Shared>,
    accept: Option<JoinHandle<()>>,
}

/// What the proxy saw, for `summary.json`.
pub struct Tally {
    pub clients: usize,
    pub max_clients: usize,
    pub delivered: u64,
    pub dropped: BTreeMap<String, u64>,
    /// Per viewer, in the order they connected: (delivered, dropped).
    pub viewers: Vec<(u64, u64)>,
}

fn spawn(shared: &Arc<Shared>, name: &str, f: impl FnOnce() + Send + 'static) {
    let cpus = shared.cpus.clone();
    let h = std::thread::Builder::new()
        .name(name.into())
        .spawn(move || {
            crate::background_threads::place_calling_thread(cpus.as_deref());
            f();
        });
    match h {
        Ok(h) => lock(&shared.threads).push(h),
        Err(e) => tracing::warn!("live view: cannot start thread {name}: {e}"),
    }
}

impl Proxy {
    /// Listens on `listener` (already bound: the `--live` address) and passes each viewer to
    /// the server at `upstream`, with a queue of `capacity` message-data frames; its threads
    /// on `cpus` (see [`crate::background_threads`]).
    pub fn start(
        listener: TcpListener,
        upstream: SocketAddr,
        capacity: usize,
        cpus: Option<Vec<usize>>,
    ) -> std::io::Result<Self> {
        listener.set_nonblocking(true)?;
        let shared = Arc::new(Shared {
            upstream,
            capacity: capacity.max(1),
            cpus: cpus.clone(),
            stop: AtomicBool::new(false),
            clients_now: AtomicUsize::new(0),
            clients_max: AtomicUsize::new(0),
            clients_total: AtomicUsize::new(0),
            delivered: AtomicU64::new(0),
            clients: Mutex::new(Vec::new()),
            dropped: Mutex::new(BTreeMap::new()),
            viewers: Mutex::new(BTreeMap::new()),
            threads: Mutex::new(Vec::new()),
        });
        let s = shared.clone();
        let accept = std::thread::Builder::new()
            .name("live-accept".into())
            .spawn(move || {
                crate::background_threads::place_calling_thread(cpus.as_deref());
                accept_loop(&listener, &s);
            })?;
        Ok(Self {
            shared,
            accept: Some(accept),
        })
    }

    /// Viewers connected now.
    pub fn clients(&self) -> usize {
        self.shared.clients_now.load(Ordering::Relaxed)
    }

    /// Waits (at most `limit`) until every viewer's connection has had, of each channel it
    /// is subscribed to, the message logged last (`last`: channel id -> log time), so that the
    /// SDK, which discards what its outbox holds when it stops, has passed everything on.
    /// False if it had not by then: the counts may miss the stream's last messages.
    pub fn wait_delivered(&self, last: &HashMap<u64, u64>, limit: Duration) -> bool {
        let t0 = Instant::now();
        loop {
            let clients = lock(&self.shared.clients).clone();
            if clients.iter().all(|c| c.has_all(last)) {
                return true;
            }
            if t0.elapsed() > limit {
                return false;
            }
            std::thread::sleep(TICK / 10);
        }
    }

    /// Stops accepting, lets each viewer take what its queue holds (at most [`DRAIN`] after
    /// the server closed it) and returns the counts. Call after the server has stopped.
    pub fn stop(mut self) -> Tally {
        let s = &self.shared;
        s.stop.store(true, Ordering::Relaxed);
        if let Some(a) = self.accept.take() {
            let _ = a.join();
        }
        let threads = std::mem::take(&mut *lock(&s.threads));
        for t in threads {
            let _ = t.join();
        }
        Tally {
            clients: s.clients_total.load(Ordering::Relaxed),
            max_clients: s.clients_max.load(Ordering::Relaxed),
            delivered: s.delivered.load(Ordering::Relaxed),
            dropped: lock(&s.dropped).clone(),
            viewers: lock(&s.viewers).values().copied().collect(),
        }
    }
}

fn accept_loop(listener: &TcpListener, s: &Arc<Shared>) {
    while !s.stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((_, from)) if s.clients_now.load(Ordering::Relaxed) >= MAX_VIEWERS => {
                tracing::warn!(%from, "live view: {MAX_VIEWERS} viewers already; refused");
            }
            Ok((viewer, from)) => {
                if let Err(e) = connect(viewer, s) {
                    tracing::warn!(%from, "live view: cannot serve a viewer: {e}");
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => std::thread::sleep(TICK / 5),
            Err(e) => {
                tracing::warn!("live view: accept: {e}");
                std::thread::sleep(TICK);
            }
        }
    }
}

/// What the kernel buffers toward a viewer (bytes): small, so that a stalled viewer backs up
/// into the counted queue rather than into megabytes of socket buffer.
const VIEWER_SEND_BUFFER: libc::c_int = 64 * 1024;

fn small_send_buffer(s: &TcpStream) {
    use std::os::fd::AsRawFd;
    // SAFETY: setsockopt on a socket this function borrows, with a valid int of its size.
    let r = unsafe {
        libc::setsockopt(
            s.as_raw_fd(),
            libc::SOL_SOCKET,
            libc::SO_SNDBUF,
            (&VIEWER_SEND_BUFFER as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        )
    };
    if r != 0 {
        tracing::debug!(
            "live view: SO_SNDBUF refused ({})",
            std::io::Error::last_os_error()
        );
    }
}

/// A viewer: its connection to the server and its three threads.
fn connect(viewer: TcpStream, s: &Arc<Shared>) -> std::io::Result<()> {
    viewer.set_nonblocking(false)?;
    let server = TcpStream::connect(s.upstream)?;
    let _ = server.set_nodelay(true);
    let _ = viewer.set_nodelay(true);
    small_send_buffer(&viewer);
    viewer.set_read_timeout(Some(TICK))?;
    viewer.set_write_timeout(Some(TICK))?;
    let now = s.clients_now.fetch_add(1, Ordering::Relaxed) + 1;
    s.clients_max.fetch_max(now, Ordering::Relaxed);
    let index = s.clients_total.fetch_add(1, Ordering::Relaxed);
    let c = Arc::new(Client::default());
    lock(&s.clients).push(c.clone());
    let (c1, c2, c3) = (c.clone(), c.clone(), c);
    let (sv1, sv2) = (server.try_clone()?, server);
    let (vw1, vw2) = (viewer.try_clone()?, viewer);
    let sh = s.clone();
    spawn(s, "live-in", move || from_server(sv1, &c1, &sh));
    let sh = s.clone();
    spawn(s, "live-out", move || {
        to_viewer(vw1, &c2, &sh, index);
        sh.clients_now.fetch_sub(1, Ordering::Relaxed);
    });
    let sh = s.clone();
    spawn(s, "live-up", move || from_viewer(vw2, sv2, &c3, &sh));
    Ok(())
}

/// The server's bytes into the queue: the handshake's answer as it is, then one entry per frame.
fn from_server(mut server: TcpStream, c: &Client, s: &Shared) {
    let mut buf = Vec::with_capacity(1 << 16);
    let mut chunk = vec![0u8; 1 << 16];
    let mut handshake = true;
    loop {
        let n = match server.read(&mut chunk) {
            Ok(0) | Err(_) => break,
            Ok(n) => n,
        };
        let capacity = s.capacity;
        buf.extend_from_slice(&chunk[..n]);
        let mut used = 0;
        if handshake {
            let Some(end) = buf.windows(4).position(|w| w == b"\r\n\r\n") else {
                continue;
            };
            push(c, buf[..end + 4].to_vec(), None, false, capacity);
            used = end + 4;
            handshake = false;
        }
        while let Some((len, opcode, fin, payload)) = next_frame(&buf[used..]) {
            let sub = (opcode == 2 && fin && payload.first() == Some(&1) && payload.len() >= 5)
                .then(|| u32::from_le_bytes([payload[1], payload[2], payload[3], payload[4]]));
            let time = opcode == 2 && fin && payload.first() == Some(&2) && payload.len() == 9;
            if opcode == 1 && fin {
                note_advertise(c, &payload);
            }
            if let Some(sub) = sub
                && payload.len() >= 13
            {
                let t = u64::from_le_bytes(payload[5..13].try_into().unwrap_or_default());
                c.note_seen(sub, t);
            }
            push(c, buf[used..used + len].to_vec(), sub, time, capacity);
            used += len;
        }
        buf.drain(..used);
    }
    let mut q = lock(&c.queue);
    q.closed = true;
    c.ready.notify_all();
}

/// Queues a frame; a full queue loses its oldest droppable frame (a message-data frame is
/// counted against its subscription).
fn push(c: &Client, bytes: Vec<u8>, sub: Option<u32>, time: bool, capacity: usize) {
    let frame = Frame { bytes, sub, time };
    let mut q = lock(&c.queue);
    if frame.droppable() {
        if q.data >= capacity
            && let Some(i) = q.frames.iter().position(Frame::droppable)
            && let Some(old) = q.frames.remove(i)
        {
            if let Some(s) = old.sub {
                *q.dropped.entry(s).or_insert(0) += 1;
            }
            q.data -= 1;
        }
        q.data += 1;
    }
    q.frames.push_back(frame);
    c.ready.notify_one();
}

fn note_advertise(c: &Client, text: &[u8]) {
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(text) else {
        return;
    };
    if v["op"] != "advertise" {
        return;
    }
    let mut t = lock(&c.topics);
    for ch in v["channels"].as_array().into_iter().flatten() {
        if let (Some(id), Some(topic)) = (ch["id"].as_u64(), ch["topic"].as_str()) {
            t.0.insert(id, topic.to_string());
        }
    }
}

/// The viewer's `subscribe` and `unsubscribe` requests.
fn note_subscribe(c: &Client, text: &[u8]) {
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(text) else {
        return;
    };
    if v["op"] == "unsubscribe" {
        let mut seen = lock(&c.seen);
        for id in v["subscriptionIds"].as_array().into_iter().flatten() {
            if let Some(id) = id.as_u64() {
                seen.active.remove(&(id as u32));
            }
        }
        return;
    }
    if v["op"] != "subscribe" {
        return;
    }
    let mut t = lock(&c.topics);
    let mut seen = lock(&c.seen);
    for s in v["subscriptions"].as_array().into_iter().flatten() {
        if let (Some(id), Some(ch)) = (s["id"].as_u64(), s["channelId"].as_u64()) {
            t.1.insert(id as u32, ch);
            seen.active.insert(id as u32, ch);
        }
    }
}

/// Writes `bytes` whole, waiting out a viewer that does not read; false when the viewer is
/// gone, or when the server has closed and `give_up` has passed.
fn write_whole(
    viewer: &mut TcpStream,
    bytes: &[u8],
    c: &Client,
    give_up: &mut Option<Instant>,
) -> bool {
    let mut at = 0;
    while at < bytes.len() {
        match viewer.write(&bytes[at..]) {
            Ok(0) => return false,
            Ok(n) => at += n,
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                if lock(&c.queue).closed {
                    let deadline = *give_up.get_or_insert_with(|| Instant::now() + DRAIN);
                    if Instant::now() > deadline {
                        return false;
                    }
                }
            }
            Err(_) => return false,
        }
    }
    true
}

/// The queue to the viewer, at the viewer's pace; at the end what it did not take is counted
/// as dropped, by channel.
fn to_viewer(mut viewer: TcpStream, c: &Client, s: &Shared, index: usize) {
    let mut give_up = None;
    loop {
        let frame = {
            let mut q = lock(&c.queue);
            loop {
                if let Some(f) = q.frames.pop_front() {
                    q.data -= usize::from(f.droppable());
                    break Some(f);
                }
                if q.closed {
                    break None;
                }
                q = c
                    .ready
                    .wait_timeout(q, TICK)
                    .map_or_else(|e| e.into_inner().0, |r| r.0);
            }
        };
        let Some(f) = frame else { break };
        if !write_whole(&mut viewer, &f.bytes, c, &mut give_up) {
            // Not delivered: this frame and the rest.
            let mut q = lock(&c.queue);
            if let Some(sub) = f.sub {
                *q.dropped.entry(sub).or_insert(0) += 1;
            }
            let rest: Vec<u32> = q.frames.drain(..).filter_map(|f| f.sub).collect();
            for sub in rest {
                *q.dropped.entry(sub).or_insert(0) += 1;
            }
            q.data = 0;
            break;
        }
        if f.sub.is_some() {
            lock(&c.queue).delivered += 1;
        }
    }
    let _ = viewer.shutdown(Shutdown::Both);
    settle(c, s, index);
}

/// This viewer's counts into the run's, by topic.
fn settle(c: &Client, s: &Shared, index: usize) {
    let q = lock(&c.queue);
    let t = lock(&c.topics);
    let mut all = lock(&s.dropped);
    for (sub, n) in &q.dropped {
        let topic =
            t.1.get(sub)
                .and_then(|ch| t.0.get(ch))
                .cloned()
                .unwrap_or_else(|| format!("subscription {sub}"));
        *all.entry(topic).or_insert(0) += n;
    }
    s.delivered.fetch_add(q.delivered, Ordering::Relaxed);
    lock(&s.viewers).insert(index, (q.delivered, q.dropped.values().sum()));
}

/// The viewer's bytes to the server, unchanged; its `subscribe` requests noted.
fn from_viewer(mut viewer: TcpStream, mut server: TcpStream, c: &Client, s: &Shared) {
    let mut buf = Vec::new();
    let mut chunk = vec![0u8; 1 << 14];
    let (mut handshake, mut parsing) = (true, true);
    loop {
        let n = match viewer.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                if s.stop.load(Ordering::Relaxed) || lock(&c.queue).closed {
                    break;
                }
                continue;
            }
            Err(_) => break,
        };
        if server.write_all(&chunk[..n]).is_err() {
            break;
        }
        if buf.len() > MAX_REQUEST {
            // No request of the protocol is this long: stop reading them (the bytes still
            // pass; later subscriptions are counted by number, not topic).
            parsing = false;
            buf = Vec::new();
        }
        if !parsing {
            continue;
        }
        buf.extend_from_slice(&chunk[..n]);
        let mut used = 0;
        if handshake {
            let Some(end) = buf.windows(4).position(|w| w == b"\r\n\r\n") else {
                continue;
            };
            used = end + 4;
            handshake = false;
        }
        while let Some((len, opcode, fin, payload)) = next_frame(&buf[used..]) {
            if opcode == 1 && fin {
                note_subscribe(c, &payload);
            }
            used += len;
        }
        buf.drain(..used);
    }
    let _ = server.shutdown(Shutdown::Both);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_cut_at_their_length_and_unmasked() {
        // A masked text frame "Hi" and the start of the next one.
        let m = [1u8, 2, 3, 4];
        let mut b = vec![0x81, 0x82];
        b.extend_from_slice(&m);
        b.extend(b"Hi".iter().enumerate().map(|(i, x)| x ^ m[i % 4]));
        b.extend_from_slice(&[0x82, 126, 0x01]);
        let (len, opcode, fin, p) = next_frame(&b).unwrap();
        assert_eq!((len, opcode, fin, p.as_slice()), (8, 1, true, &b"Hi"[..]));
        assert!(next_frame(&b[len..]).is_none(), "incomplete: wait for more");
        // A 16-bit length.
        let mut big = vec![0x82, 126, 0x01, 0x00];
        big.extend(std::iter::repeat_n(7u8, 256));
        assert_eq!(next_frame(&big).unwrap().0, 260);
    }

    #[test]
    fn a_full_queue_drops_its_oldest_message_data_and_counts_it() {
        let c = Client::default();
        push(&c, b"advertise".to_vec(), None, false, 2);
        for sub in [1, 2, 1] {
            push(&c, vec![sub as u8], Some(sub), false, 2);
        }
        let q = lock(&c.queue);
        assert_eq!(q.data, 2);
        assert_eq!(q.dropped.get(&1), Some(&1), "the first frame of sub 1 went");
        let kept: Vec<_> = q.frames.iter().map(|f| f.sub).collect();
        assert_eq!(kept, vec![None, Some(2), Some(1)], "the advertise stays");
    }

    #[test]
    fn time_frames_take_room_and_go_oldest_first_uncounted() {
        let c = Client::default();
        push(&c, b"time 0".to_vec(), None, true, 2);
        push(&c, vec![1], Some(1), false, 2);
        // Full: the oldest droppable frame is the time frame; it goes, and is no channel's.
        push(&c, b"time 1".to_vec(), None, true, 2);
        let q = lock(&c.queue);
        assert_eq!(q.data, 2);
        assert!(q.dropped.is_empty(), "{:?}", q.dropped);
        let kept: Vec<_> = q.frames.iter().map(|f| f.bytes.clone()).collect();
        assert_eq!(kept, vec![vec![1], b"time 1".to_vec()]);
    }
}
