//! `launcher sim --live`: a WebSocket client speaking the Foxglove protocol
//! (`foxglove.sdk.v1`: advertise, subscribe, binary message data) subscribes to every
//! channel and decodes a message of each against the schema the server advertised; then it
//! stalls for 5 s, reading nothing, with a small receive buffer so that the server's queue
//! for it fills. The run must not notice: its wall time, paced to real time, is the same as
//! a run without a viewer (by ratio), and its MCAP file is the same, byte for byte. What the
//! viewer lost is counted (`live.dropped`): with what it got, every message from its first on.
//!
//! `launcher run --mode realtime --live`: the same against the plant node's server, with a
//! second viewer that keeps up (and loses nothing), the plant's loop statistics compared with
//! a run without a viewer; and bad `--live` values refused before anything starts.
#![allow(clippy::unwrap_used)]

mod support;
use base64::Engine;
use prost::Message as _;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::net::{SocketAddr, TcpStream};
use std::process::Stdio;
use std::time::{Duration, Instant};
use support::*;
use tungstenite::Message;
use tungstenite::client::IntoClientRequest;

const DURATION_S: f64 = 7.0;
const STALL: Duration = Duration::from_secs(5);
/// The subprotocol of foxglove 0.30's server: `foxglove.sdk.v1` (the successor of
/// `foxglove.websocket.v1`, which it no longer accepts; the same advertise, subscribe and
/// binary message data).
const SUBPROTOCOL: &str = "foxglove.sdk.v1";

fn sim_args(out: &std::path::Path) -> Vec<String> {
    sim_args_for(out, DURATION_S)
}

/// `launcher sim` of the paper scenario for `duration_s`, paced to real time.
fn sim_args_for(out: &std::path::Path, duration_s: f64) -> Vec<String> {
    [
        "sim",
        "scenarios/paper_passivity.toml",
        "--duration",
        &duration_s.to_string(),
        "--pace",
        "1.0",
        "--no-figures",
        "--out",
        out.to_str().unwrap(),
    ]
    .map(String::from)
    .to_vec()
}

/// The channel as advertised: topic, schema name, and our descriptor (None: well-known).
struct Advertised {
    topic: String,
    schema_name: String,
    descriptor: Option<prost_types::DescriptorProto>,
}

fn advertised(v: &serde_json::Value) -> BTreeMap<u64, Advertised> {
    let mut out = BTreeMap::new();
    for c in v["channels"].as_array().unwrap() {
        assert_eq!(c["encoding"], "protobuf", "{c}");
        assert_eq!(c["schemaEncoding"], "protobuf", "{c}");
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(c["schema"].as_str().unwrap())
            .unwrap();
        let set = prost_types::FileDescriptorSet::decode(&bytes[..]).unwrap();
        let name = c["schemaName"].as_str().unwrap().to_string();
        let descriptor = name.starts_with("satbot.").then(|| {
            let d = set.file[0].message_type[0].clone();
            assert_eq!(format!("satbot.{}", d.name()), name);
            d
        });
        out.insert(
            c["id"].as_u64().unwrap(),
            Advertised {
                topic: c["topic"].as_str().unwrap().to_string(),
                schema_name: name,
                descriptor,
            },
        );
    }
    out
}

fn varint(b: &[u8], i: &mut usize) -> u64 {
    let (mut v, mut shift) = (0u64, 0);
    loop {
        let byte = b[*i];
        *i += 1;
        v |= u64::from(byte & 0x7f) << shift;
        if byte < 0x80 {
            return v;
        }
        shift += 7;
    }
}

/// Decodes a flat protobuf message by the wire format and checks it against `d`: known field
/// numbers, the wire type their type implies, every singular field present.
fn check(d: &prost_types::DescriptorProto, b: &[u8]) {
    use prost_types::field_descriptor_proto::{Label, Type};
    let mut seen = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let key = varint(b, &mut i);
        let f = d
            .field
            .iter()
            .find(|f| i64::from(f.number()) == (key >> 3) as i64)
            .unwrap_or_else(|| panic!("{}: field {}", d.name(), key >> 3));
        match (key & 7, f.label(), f.r#type()) {
            (0, Label::Optional, Type::Uint64 | Type::Int64) => {
                varint(b, &mut i);
            }
            (1, Label::Optional, Type::Double) => i += 8,
            (2, Label::Repeated, Type::Double) => {
                let n = varint(b, &mut i) as usize;
                assert_eq!(n % 8, 0);
                i += n;
            }
            other => panic!("{}.{}: {other:?}", d.name(), f.name()),
        }
        seen.push(f.number());
    }
    assert_eq!(i, b.len());
    for f in &d.field {
        if f.label() != Label::Repeated {
            assert!(
                seen.contains(&f.number()),
                "{}.{} missing",
                d.name(),
                f.name()
            );
        }
    }
}

/// Connects with a receive buffer of a few KiB, so that a stall backs up into the server.
fn connect(addr: SocketAddr) -> tungstenite::WebSocket<TcpStream> {
    let s = socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::STREAM, None).unwrap();
    s.set_recv_buffer_size(4096).unwrap();
    s.connect(&addr.into()).unwrap();
    let stream: TcpStream = s.into();
    stream
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    let mut req = format!("ws://{addr}").into_client_request().unwrap();
    req.headers_mut()
        .insert("Sec-WebSocket-Protocol", SUBPROTOCOL.parse().unwrap());
    let (ws, resp) = tungstenite::client::client(req, stream).unwrap();
    assert_eq!(resp.headers()["Sec-WebSocket-Protocol"], SUBPROTOCOL);
    ws
}

/// Reads until `channels` are advertised; subscribes to all of them (subscription id = channel id).
fn subscribe_all(ws: &mut tungstenite::WebSocket<TcpStream>) -> BTreeMap<u64, Advertised> {
    loop {
        if let Message::Text(t) = ws.read().unwrap() {
            let v: serde_json::Value = serde_json::from_str(&t).unwrap();
            if v["op"] == "advertise" {
                let channels = advertised(&v);
                let subs: Vec<_> = channels
                    .keys()
                    .map(|id| serde_json::json!({ "id": id, "channelId": id }))
                    .collect();
                let msg = serde_json::json!({ "op": "subscribe", "subscriptions": subs });
                ws.send(Message::Text(msg.to_string().into())).unwrap();
                return channels;
            }
        }
    }
}

/// One binary message data frame: (subscription id, log time ns, payload).
fn message_data(b: &[u8]) -> Option<(u64, u64, &[u8])> {
    (b.first() == Some(&1)).then(|| {
        let sub = u32::from_le_bytes(b[1..5].try_into().unwrap());
        let t = u64::from_le_bytes(b[5..13].try_into().unwrap());
        (u64::from(sub), t, &b[13..])
    })
}

fn decode(ch: &Advertised, payload: &[u8]) {
    match &ch.descriptor {
        Some(d) => check(d, payload),
        None => {
            assert_eq!(ch.schema_name, "foxglove.FrameTransforms");
            let tf = foxglove::schemas::FrameTransforms::decode(payload).unwrap();
            assert_eq!(tf.transforms[0].child_frame_id, "satellite");
        }
    }
}

/// The period of a message's log time (ns of simulated time, `T_m` = 1 ms).
fn period_of(t_ns: u64) -> u64 {
    (t_ns as f64 / 1e6).round() as u64
}

/// `cmd` started with `--live` on a free port; the address it serves, read from its stderr
/// (`launcher: live at ws://ADDR`), the rest of which is read to the end by a thread.
fn spawn_live(cmd: std::process::Command) -> (std::process::Child, SocketAddr) {
    let (child, addr, _rest) = spawn_live_logged(cmd);
    (child, addr)
}

/// [`spawn_live`], and the rest of its stderr, once it has ended.
fn spawn_live_logged(
    mut cmd: std::process::Command,
) -> (
    std::process::Child,
    SocketAddr,
    std::thread::JoinHandle<String>,
) {
    let mut child = cmd
        .args(["--live", "127.0.0.1:0"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    // The lines before the address are kept too: the recording node's own lines (its wait)
    // may come before or after the launcher's `live at`, as the processes' timing has it.
    let mut before = String::new();
    let addr: SocketAddr = loop {
        let mut line = String::new();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "no address line");
        before.push_str(&line);
        if let Some(rest) = line.split("live at ws://").nth(1) {
            break rest.split_whitespace().next().unwrap().parse().unwrap();
        }
    };
    let rest = std::thread::spawn(move || {
        let mut s = before;
        let _ = std::io::Read::read_to_string(&mut stderr, &mut s);
        s
    });
    (child, addr, rest)
}

#[test]
fn a_live_viewer_gets_every_channel_and_a_stalled_one_does_not_slow_the_run() {
    let _machine = beside_others();
    let (plain, live) = (temp_dir("live-none"), temp_dir("live-view"));
    let r = launcher().args(sim_args(&plain)).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let a = summary(&plain);
    assert!(a["live"].is_null(), "not live: null");

    let mut cmd = launcher();
    cmd.args(sim_args(&live));
    let (mut child, addr) = spawn_live(cmd);
    let mut ws = connect(addr);
    let channels = subscribe_all(&mut ws);
    let mut topics: Vec<&str> = channels.values().map(|c| c.topic.as_str()).collect();
    topics.sort();
    // The file's channels, and the live view's decimated ones.
    let decimated: Vec<String> = sim::decimated_channels::decimated_channels()
        .into_iter()
        .map(|(t, _)| t)
        .collect();
    let mut want = sim::mcap_topics();
    want.extend(decimated.iter().map(String::as_str));
    want.sort();
    assert_eq!(topics, want);
    // One decoded message of every channel.
    let mut decoded = BTreeMap::new();
    let mut states = 0u64;
    let mut first_k = None;
    while decoded.len() < channels.len() {
        if let Message::Binary(b) = ws.read().unwrap()
            && let Some((sub, t, payload)) = message_data(&b)
        {
            let ch = &channels[&sub];
            decode(ch, payload);
            if ch.topic == "/plant/state" {
                states += 1;
                first_k.get_or_insert(period_of(t));
            }
            *decoded.entry(sub).or_insert(0u32) += 1;
        }
    }
    let first_k = first_k.unwrap();
    // The viewer stalls; then reads what still comes until the server closes.
    let stalled_at = Instant::now();
    std::thread::sleep(STALL);
    let mut last_t = 0;
    loop {
        match ws.read() {
            Ok(Message::Binary(b)) => {
                if let Some((sub, t, payload)) = message_data(&b)
                    && channels[&sub].topic == "/plant/state"
                {
                    decode(&channels[&sub], payload);
                    states += 1;
                    last_t = t;
                }
            }
            Ok(_) => {}
            Err(_) => break,
        }
    }
    let status = child.wait().unwrap();
    assert!(status.success(), "{status}");
    let stalled_for = stalled_at.elapsed();
    let b = summary(&live);
    let sent = (DURATION_S * 1000.0) as u64;
    eprintln!(
        "viewer: {states} of {sent} /plant/state messages (the rest dropped while it stalled), \
         last at t = {:.3} s; wall {} s without a viewer, {} s with; pace {} / {}",
        last_t as f64 * 1e-9,
        a["wall_s"],
        b["wall_s"],
        a["pace"],
        b["pace"]
    );
    assert!(stalled_for >= STALL);
    assert!(states < sent, "the stall lost nothing: it did not back up");
    assert!(
        last_t as f64 * 1e-9 > DURATION_S - 1.0,
        "the stream went on"
    );
    assert_eq!(b["live"]["max_clients"], 1);
    assert_eq!(
        b["live"]["writer_waits"], 0,
        "the run waited for the MCAP writer"
    );
    // What the viewer did not get is counted: with what it got, every /plant/state message
    // from its first on.
    let dropped = b["live"]["dropped_by_channel"]["/plant/state"]
        .as_u64()
        .unwrap_or(0);
    assert!(b["live"]["dropped"].as_u64().unwrap() >= dropped && dropped > 0);
    assert_eq!(
        states + dropped,
        sent - first_k,
        "received {states} + dropped {dropped} of the {} from period {first_k}",
        sent - first_k
    );
    // The run did not wait for the viewer: paced to real time, its wall time is the plain
    // run's (a writer blocked by the viewer would hold the run up to 3 s once its 2 s of
    // queue filled).
    let ratio = b["wall_s"].as_f64().unwrap() / a["wall_s"].as_f64().unwrap();
    assert!((0.9..1.1).contains(&ratio), "wall time ratio {ratio}");
    // And the file is what a run without a viewer writes.
    let fa = std::fs::read(plain.join("recording.mcap")).unwrap();
    let fb = std::fs::read(live.join("recording.mcap")).unwrap();
    assert!(fa == fb, "the viewer changed the recording");
    let _ = std::fs::remove_dir_all(&plain);
    let _ = std::fs::remove_dir_all(&live);
}

const RUN_S: f64 = 8.0;

fn run_cmd(out: &std::path::Path, prefix: &str) -> std::process::Command {
    let mut c = launcher();
    run_args(
        &mut c,
        "scenarios/paper_passivity.toml",
        "realtime",
        out,
        prefix,
    );
    c.args(["--duration", &RUN_S.to_string()]);
    c
}

/// A viewer that reads everything as it comes and decodes every message: the /plant/state
/// messages it got, the period of its first, and whether every channel came.
fn keep_up(addr: SocketAddr) -> (u64, u64, bool) {
    let mut ws = connect(addr);
    let info = loop {
        if let Message::Text(t) = ws.read().unwrap() {
            let v: serde_json::Value = serde_json::from_str(&t).unwrap();
            if v["op"] == "serverInfo" {
                break v;
            }
        }
    };
    // The server's clock is the simulated time: the viewer stamps what it gets with it.
    let caps = info["capabilities"].as_array().unwrap();
    assert!(caps.iter().any(|c| c == "time"), "{info}");
    let channels = subscribe_all(&mut ws);
    // Time frames (binary opcode 2): how many, the latest, and the latest /plant/state time.
    let (mut times, mut clock, mut last_state) = (0u64, 0u64, 0u64);
    let (mut n, mut first, mut seen) = (0, None, std::collections::BTreeSet::new());
    // Channels the server has unadvertised: a message on one of them after that is on a
    // subscription the viewer no longer has (Foxglove and Lichtblick report each as "unknown
    // subscription id"; the recorder once closed its channels before the last data went out).
    let mut gone = std::collections::BTreeSet::new();
    loop {
        match ws.read() {
            Ok(Message::Binary(b)) => {
                if let Some((sub, t, payload)) = message_data(&b) {
                    assert!(
                        !gone.contains(&sub),
                        "a message on channel {sub} after its unadvertise"
                    );
                    decode(&channels[&sub], payload);
                    seen.insert(sub);
                    if channels[&sub].topic == "/plant/state" {
                        n += 1;
                        first.get_or_insert(period_of(t));
                        last_state = t;
                    }
                } else if b.first() == Some(&2) && b.len() == 9 {
                    let t = u64::from_le_bytes(b[1..9].try_into().unwrap());
                    assert!(t >= clock, "the clock went back: {clock} ns, then {t} ns");
                    (clock, times) = (t, times + 1);
                }
            }
            Ok(Message::Text(t)) => {
                let v: serde_json::Value = serde_json::from_str(&t).unwrap();
                if v["op"] == "unadvertise" {
                    gone.extend(
                        v["channelIds"]
                            .as_array()
                            .unwrap()
                            .iter()
                            .map(|c| c.as_u64().unwrap()),
                    );
                }
            }
            Ok(_) => {}
            Err(_) => break,
        }
    }
    // One time frame per period, from when the viewer connected (before it subscribed), up to
    // the last period's (the SDK's control queue may pass the data queue by a few).
    assert!(
        times + 5 >= n,
        "{times} time frames for {n} /plant/state messages"
    );
    assert!(
        clock + 10_000_000 >= last_state,
        "clock {clock} ns, last state {last_state} ns"
    );
    (n, first.unwrap(), seen.len() == channels.len())
}

/// A kernel CPU list (`0`, `0-1`, `0,2-3`).
fn cpu_list(s: &str) -> Vec<u64> {
    s.split(',')
        .flat_map(|r| match r.split_once('-') {
            Some((a, b)) => (a.trim().parse().unwrap()..=b.trim().parse().unwrap()).collect(),
            None => vec![r.trim().parse::<u64>().unwrap()],
        })
        .collect()
}

/// The plant's share of periods not run on time (deadline missed, or skipped whole).
fn late_share(summary: &serde_json::Value) -> f64 {
    let p = &summary["timing"]["plant"];
    let late = p["deadline_misses"].as_u64().unwrap() + p["skipped_periods"].as_u64().unwrap();
    late as f64 / summary["ticks"].as_f64().unwrap()
}

/// The ending of a real-time run as `assert_ran_to_its_end` judges it, for a spawned run.
fn ran_to_its_end(status: std::process::ExitStatus, out: &std::path::Path) -> serde_json::Value {
    let s = summary(out);
    if status.code() == Some(1) && s["failure"]["reason"] == "stale" {
        eprintln!("host stall: {} latched stale", s["failure"]["node"]);
    } else {
        assert!(status.success(), "{status}");
    }
    assert!(s["verdict"].is_string());
    s
}

/// `launcher run --mode realtime --live`: two viewers on the plant's server; one reads all
/// along and loses nothing, the other decodes every channel, stalls 5 s and loses what its
/// queue could not hold, counted. The plant's loop is on time as often as in the same run
/// without a viewer (by ratio), and the server's threads are not real-time ones.
#[test]
fn a_real_time_run_is_served_live_and_a_stalled_viewer_does_not_slow_its_loops() {
    let _machine = realtime_alone();
    let (plain, live) = (temp_dir("run-none"), temp_dir("run-live"));
    let p = prefix("lvr");
    let r = run_cmd(&plain, &p).output().unwrap();
    let a = assert_ran_to_its_end(&r, &plain);
    assert!(a["live"].is_null(), "not live: null");

    let (mut child, addr) = spawn_live(run_cmd(&live, &p));
    let mut ws = connect(addr);
    let channels = subscribe_all(&mut ws);
    let reader = std::thread::spawn(move || keep_up(addr));
    let mut decoded = std::collections::BTreeSet::new();
    let (mut states, mut first_k) = (0u64, None);
    let mut stalled = false;
    while let Ok(m) = ws.read() {
        if let Message::Binary(b) = m
            && let Some((sub, t, payload)) = message_data(&b)
        {
            decode(&channels[&sub], payload);
            if channels[&sub].topic == "/plant/state" {
                states += 1;
                first_k.get_or_insert(period_of(t));
            }
            decoded.insert(sub);
        }
        if !stalled && decoded.len() == channels.len() {
            // One decoded message of every channel: now the viewer stalls.
            std::thread::sleep(STALL);
            stalled = true;
        }
    }
    assert!(stalled, "not every channel came");
    let b = ran_to_its_end(child.wait().unwrap(), &live);
    let (kept, kept_first, every_channel) = reader.join().unwrap();
    assert!(
        every_channel,
        "the viewer that kept up did not get every channel"
    );
    let (n, first_k) = (b["ticks"].as_u64().unwrap(), first_k.unwrap());
    let l = &b["live"];
    let dropped = l["dropped_by_channel"]["/plant/state"]
        .as_u64()
        .unwrap_or(0);
    eprintln!(
        "stalled viewer: {states} + {dropped} dropped of {} /plant/state; keeping up: {kept} of {}; \
         plant late share {:.4} without a viewer, {:.4} with; live {l}",
        n - first_k,
        n - kept_first,
        late_share(&a),
        late_share(&b)
    );
    assert_eq!(l["max_clients"], 2);
    assert_eq!(
        l["viewers"][1]["dropped"], 0,
        "the viewer that kept up lost nothing"
    );
    assert_eq!(
        kept,
        n - kept_first,
        "and got every message from its first on"
    );
    assert!(dropped > 0, "the stall did not back up");
    assert_eq!(l["viewers"][0]["dropped"], l["dropped"]);
    assert_eq!(
        states + dropped,
        n - first_k,
        "what the stalled viewer got or lost"
    );
    // The server's, the proxy's and the writer's threads: never real-time ones, and off the
    // CPU of the 1 kHz loops where the plant was placed on one.
    let plant_cpus = &b["timing"]["plant"]["sched"]["cpus"];
    // Placed only where the run may use more than one CPU (this process's, which the
    // launcher inherits: `taskset -c 0` leaves nowhere else to go).
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let allowed = status
        .lines()
        .find_map(|l| l.strip_prefix("Cpus_allowed_list:"))
        .map(cpu_list)
        .unwrap();
    let placed = allowed.len() > 1;
    let threads = l["threads"].as_array().unwrap();
    for name in ["live-view", "live-accept", "live-out", "mcap-writer"] {
        assert!(
            threads.iter().any(|t| t["name"] == name),
            "{name}: {threads:?}"
        );
    }
    for t in threads {
        assert_eq!(t["policy"], "other", "{t}");
        if let (true, Some([c])) = (placed, plant_cpus.as_array().map(Vec::as_slice)) {
            let cpus = cpu_list(t["cpus"].as_str().unwrap());
            assert!(
                !cpus.contains(&c.as_u64().unwrap()),
                "{t} on the plant's CPU {c}"
            );
        }
    }
    // The loop did not wait for the viewer: a writer held up by it would have skipped the
    // 3 s of periods left once its 2 s of queue filled (a late share above 0.3).
    // Host noise alone has given 0.04 here (other builds on 2 cores), hence the margin.
    let (la, lb) = (late_share(&a), late_share(&b));
    assert!(
        lb <= 2.0 * la + 0.1,
        "late share {lb} with a stalled viewer, {la} without"
    );
    assert_eq!(l["writer_waits"], 0, "the loop waited for the MCAP writer");
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(live_nodes(&p).is_empty());
    let _ = std::fs::remove_dir_all(&plain);
    let _ = std::fs::remove_dir_all(&live);
}

/// A `--live` value that is no address, or one this host cannot listen on: refused before
/// the run starts anything, the flag named, exit status 2.
#[test]
fn a_bad_live_address_is_refused_naming_the_flag() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    for (value, says) in [
        ("localhost", "not an address"),
        ("127.0.0.1:99999", "not an address"),
        (&format!("127.0.0.1:{port}")[..], "cannot listen"),
        ("192.0.2.1:8765", "cannot listen"),
    ] {
        let out = temp_dir("live-bad");
        let p = prefix("lvb");
        let r = run_cmd(&out, &p).args(["--live", value]).output().unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{value}: {err}");
        assert!(
            err.contains(&format!("--live {value}")) && err.contains(says),
            "{err}"
        );
        assert!(!out.exists(), "{value}: an output folder was made");
        assert!(leftovers(&p).is_empty() && live_nodes(&p).is_empty());
    }
}

/// `launcher run --plant bridge --live` (lock-step): the bridge node writes the recording and
/// serves it; a viewer decodes every channel, and what it got with what it lost is every
/// `/plant/state` message from its first on.
#[test]
fn a_bridge_run_is_served_live_by_the_bridge_node() {
    let _machine = beside_others();
    let out = temp_dir("bridge-live");
    let sc = support::bridge_kit::scenario(3.0, &out, support::bridge_kit::free_ports(), "");
    let p = prefix("lvbr");
    let (mut child, addr) = spawn_live(support::bridge_kit::launcher_in("lockstep", &sc, &out, &p));
    let (got, first, every_channel) = keep_up(addr);
    let status = child.wait().unwrap();
    assert!(status.success(), "{status}");
    let s = summary(&out);
    let l = &s["live"];
    let n = s["ticks"].as_u64().unwrap();
    let lost = l["dropped_by_channel"]["/plant/state"]
        .as_u64()
        .unwrap_or(0);
    eprintln!(
        "bridge viewer: {got} + {lost} dropped of {} from period {first}",
        n - first
    );
    assert!(every_channel, "not every channel came");
    assert_eq!(l["max_clients"], 1);
    assert_eq!(l["dropped_counted"], true);
    assert_eq!(got + lost, n - first);
    assert!(
        l["threads"]
            .as_array()
            .unwrap()
            .iter()
            .all(|t| t["policy"] == "other")
    );
    assert!(leftovers(&p).is_empty() && live_nodes(&p).is_empty());
    remove_run(&out);
}

/// A viewer that connects `after` the server is up, subscribes to every channel and reads to
/// the end: per topic, the messages it got and the period of the first.
fn late_viewer(addr: SocketAddr, after: Duration) -> BTreeMap<String, (u64, u64)> {
    std::thread::sleep(after);
    let mut ws = connect(addr);
    let channels = subscribe_all(&mut ws);
    let mut got: BTreeMap<String, (u64, u64)> = BTreeMap::new();
    while let Ok(m) = ws.read() {
        if let Message::Binary(b) = m
            && let Some((sub, t, payload)) = message_data(&b)
        {
            let ch = &channels[&sub];
            decode(ch, payload);
            got.entry(ch.topic.clone()).or_insert((0, period_of(t))).0 += 1;
        }
    }
    got
}

const WAIT_RUN_S: f64 = 2.0;

/// `--live-wait`: a viewer that connects 1 s after the server is up and subscribes gets the
/// run from its first period (log time 0) on; the run waited for it, as `live.wait` says, and
/// the log says so. Its decimated channels are advertised and hold one message every 20 ms of
/// the run (duration x 50 Hz), the full-rate ones every period.
#[test]
fn with_live_wait_a_late_viewer_gets_the_run_from_its_first_period() {
    let _machine = beside_others();
    let out = temp_dir("live-wait");
    let mut cmd = launcher();
    cmd.args(sim_args_for(&out, WAIT_RUN_S))
        .args(["--live-wait", "30"]);
    let (mut child, addr, log) = spawn_live_logged(cmd);
    let got = late_viewer(addr, Duration::from_secs(1));
    let status = child.wait().unwrap();
    let log = log.join().unwrap();
    assert!(status.success(), "{status}: {log}");
    let s = summary(&out);
    let l = &s["live"];
    eprintln!("viewer got {got:?}; live {l}");
    assert!(
        log.contains("waiting up to 30 s for a viewer at ws://"),
        "{log}"
    );
    assert!(log.contains("starting the run"), "{log}");
    let w = &l["wait"];
    assert_eq!(w["viewer_at_first_period"], true, "{w}");
    assert_eq!(w["limit_s"], 30.0);
    let waited = w["waited_s"].as_f64().unwrap();
    assert!((1.0..30.0).contains(&waited), "waited {waited} s");
    assert_eq!(l["dropped"], 0, "{l}");
    let ticks = s["ticks"].as_u64().unwrap();
    assert_eq!(ticks, (WAIT_RUN_S * 1000.0) as u64);
    for topic in ["/plant/state", "/errors", "/passivity/command"] {
        assert_eq!(
            got[topic],
            (ticks, 0),
            "{topic}: every period from the first"
        );
        let d = format!("/decimated{topic}");
        let want = (WAIT_RUN_S * sim::decimated_channels::DECIMATED_HZ) as u64;
        assert_eq!(got[&d], (want, 0), "{d}: duration x 50 Hz from the first");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// `--live-wait` with no viewer: the run starts once the wait is over, with a warning, and
/// `live.wait` says no viewer was there; without `--live-wait`, `live.wait` is null.
#[test]
fn with_live_wait_and_no_viewer_the_run_starts_unwatched_after_the_wait() {
    let out = temp_dir("live-wait-none");
    let r = launcher()
        .args(sim_args_for(&out, 0.2))
        .args(["--live", "127.0.0.1:0", "--live-wait", "0.5"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert!(
        err.contains("no viewer subscribed within 0.5 s; the run starts unwatched"),
        "{err}"
    );
    let w = &summary(&out)["live"]["wait"];
    assert_eq!(w["viewer_at_first_period"], false, "{w}");
    assert!(w["waited_s"].as_f64().unwrap() >= 0.5, "{w}");
    let r = launcher()
        .args(sim_args_for(&out, 0.2))
        .args(["--live", "127.0.0.1:0", "--force"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let l = &summary(&out)["live"];
    assert!(l.is_object() && l["wait"].is_null(), "no wait asked: {l}");
    let _ = std::fs::remove_dir_all(&out);
}

/// `--live-wait` without `--live`, or not a positive number of seconds: a usage error naming
/// the flag, exit status 2, before anything starts (sim and run).
#[test]
fn a_bad_live_wait_is_refused_naming_the_flag() {
    let cases: [(&[&str], &str); 5] = [
        (&["--live-wait", "5"], "only with --live"),
        (&["--live", "127.0.0.1:0", "--live-wait", "0"], "positive"),
        (&["--live", "127.0.0.1:0", "--live-wait", "-1"], "positive"),
        (&["--live", "127.0.0.1:0", "--live-wait", "nan"], "positive"),
        (&["--live", "127.0.0.1:0", "--live-wait", "inf"], "positive"),
    ];
    for (flags, says) in cases {
        let out = temp_dir("live-wait-bad");
        let r = launcher()
            .args(sim_args_for(&out, 0.2))
            .args(flags)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "sim {flags:?}: {err}");
        assert!(err.contains("--live-wait") && err.contains(says), "{err}");
        assert!(!out.exists(), "sim {flags:?}: an output folder was made");
        let p = prefix("lvw");
        let mut c = launcher();
        run_args(
            &mut c,
            "scenarios/paper_passivity.toml",
            "lockstep",
            &out,
            &p,
        );
        let r = c.args(flags).output().unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "run {flags:?}: {err}");
        assert!(err.contains("--live-wait") && err.contains(says), "{err}");
        assert!(!out.exists(), "run {flags:?}: an output folder was made");
        assert!(leftovers(&p).is_empty() && live_nodes(&p).is_empty());
    }
}

/// `launcher run --live --live-wait` (lock-step): the plant node waits for the viewer before
/// its first period, the controllers meanwhile waiting for their wake-ups, and the viewer
/// that came 1 s late gets every period from the first.
#[test]
fn a_run_waits_in_the_plant_node_for_its_first_viewer() {
    let _machine = beside_others();
    let out = temp_dir("run-live-wait");
    let p = prefix("lvrw");
    let mut c = launcher();
    run_args(
        &mut c,
        "scenarios/paper_passivity.toml",
        "lockstep",
        &out,
        &p,
    );
    c.args(["--duration", "1", "--pace", "1", "--live-wait", "30"]);
    let (mut child, addr, log) = spawn_live_logged(c);
    let got = late_viewer(addr, Duration::from_secs(1));
    let status = child.wait().unwrap();
    let log = log.join().unwrap();
    assert!(status.success(), "{status}: {log}");
    assert!(log.contains("waiting up to 30 s for a viewer"), "{log}");
    let s = summary(&out);
    let w = &s["live"]["wait"];
    assert_eq!(w["viewer_at_first_period"], true, "{w}");
    assert!(w["waited_s"].as_f64().unwrap() >= 1.0, "{w}");
    assert_eq!(got["/plant/state"], (s["ticks"].as_u64().unwrap(), 0));
    assert_eq!(got["/decimated/plant/state"], (50, 0));
    assert!(leftovers(&p).is_empty() && live_nodes(&p).is_empty());
    remove_run(&out);
}
