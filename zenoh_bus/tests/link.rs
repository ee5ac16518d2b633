//! Two ends of the link in one process, on the loopback: messages and wake-ups cross in
//! order, bad frames are counted and dropped, and a peer without the credentials is refused.

#![allow(clippy::unwrap_used)]

use messages::{BaseCommand, PlantState};
use schedule::NodeId;
use std::time::Duration;
use transport::{Drain, Listen, Notify, Publish, Transport};
use zenoh_bus::frame::{self, Kind};
use zenoh_bus::{Credentials, LinkConfig, Side, ZenohBus};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn secrets(name: &str, lines: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("zenoh_link_{name}_{}", std::process::id()));
    std::fs::write(&p, lines).unwrap();
    p
}

fn end(side: Side, port: u16, auth: Option<Credentials>) -> ZenohBus {
    let ep = format!("tcp/127.0.0.1:{port}");
    let (listen, connect) = match side {
        Side::Host => (vec![ep], vec![]),
        Side::Remote => (vec![], vec![ep]),
    };
    ZenohBus::open(&LinkConfig {
        side,
        listen,
        connect,
        auth,
        lossless: true,
    })
    .unwrap()
}

fn creds(user: &str, password: &str, file: &std::path::Path) -> Option<Credentials> {
    Some(Credentials {
        user: user.into(),
        password: password.into(),
        dictionary: file.to_path_buf(),
    })
}

#[test]
fn messages_and_wakes_cross_in_order_and_bad_frames_are_counted_and_dropped() {
    let port = free_port();
    let host = end(Side::Host, port, None);
    let remote = end(Side::Remote, port, None);
    assert!(host.wait_peer(Duration::from_secs(10)).unwrap());
    assert!(remote.wait_peer(Duration::from_secs(10)).unwrap());
    let states = remote.subscriber_buffered::<PlantState>(4).unwrap();
    let base_wake = remote.listener(NodeId::Base).unwrap();
    remote.ready().unwrap();
    assert!(host.wait_peer_ready(Duration::from_secs(10)).unwrap());

    // Bad frames first: garbage, another version, a wrong size, an unknown topic.
    let good = {
        let mut b = vec![];
        let s = PlantState {
            tick: 1,
            ..Default::default()
        };
        frame::encode(
            &mut b,
            Kind::Message,
            frame::type_id("plant/state"),
            (0, 0),
            frame::message_bytes(&s).unwrap(),
        );
        b
    };
    host.send_raw(b"GET / HTTP/1.1\r\n\r\n".to_vec()).unwrap();
    let mut v = good.clone();
    v[4] = 9;
    host.send_raw(v).unwrap();
    host.send_raw(good[..good.len() - 1].to_vec()).unwrap();
    let mut u = good.clone();
    u[8..12].copy_from_slice(&frame::type_id("launcher/supervision").to_le_bytes());
    host.send_raw(u).unwrap();

    // Then five states and a wake: the wake arrives after every state it follows.
    let p = host.publisher::<PlantState>().unwrap();
    let n = host.notifier(NodeId::Base).unwrap();
    for tick in 10..15 {
        p.send(&PlantState {
            tick,
            ..Default::default()
        })
        .unwrap();
    }
    n.notify_id(3).unwrap();
    assert_eq!(base_wake.wait_ids(Duration::from_secs(10)).unwrap(), 1 << 3);
    let mut got = vec![];
    states.drain(|s| got.push(s.tick)).unwrap();
    assert_eq!(
        got,
        [11, 12, 13, 14],
        "depth 4: the oldest dropped, order kept"
    );

    // A type that does not cross is refused at the port.
    assert!(host.publisher::<messages::Supervision>().is_err());
    // The remote's answer comes back.
    let cmds = host.subscriber_buffered::<BaseCommand>(2).unwrap();
    remote
        .publisher::<BaseCommand>()
        .unwrap()
        .send(&BaseCommand {
            tick: 7,
            ..Default::default()
        })
        .unwrap();
    let mut seen = 0;
    for _ in 0..100 {
        seen = host
            .wait_activity(seen, Duration::from_millis(100))
            .unwrap();
        if let Some(c) = cmds.latest().unwrap() {
            assert_eq!(c.tick, 7);
            break;
        }
    }
    let r = remote.report();
    assert_eq!(
        (
            r.dropped_garbage,
            r.dropped_version,
            r.dropped_size,
            r.dropped_unknown
        ),
        (1, 1, 1, 1),
        "{r:?}"
    );
    assert!(r.shared_clock, "one process: one clock");
    let lat = r.latency.iter().find(|l| l.topic == "plant/state").unwrap();
    assert_eq!(lat.frames, 5, "only the well-formed states are timed");
    assert!(lat.p99_us.is_some());
    // The hand-made frames carried sequence number 0 each: no loss is invented from them.
    host.close();
    let mut seen = 0;
    for _ in 0..100 {
        if !remote.peer_alive() {
            break;
        }
        seen = remote
            .wait_activity(seen, Duration::from_millis(100))
            .unwrap();
    }
    assert!(!remote.peer_alive(), "a closed peer is seen gone");
    assert_eq!(remote.report().peer_losses, 1);
}

#[test]
fn a_peer_without_the_credentials_is_refused_and_cannot_command() {
    let port = free_port();
    let dict = secrets("dict", "host:h-secret\nsatellite:s-secret\n");
    let host = end(Side::Host, port, creds("host", "h-secret", &dict));
    let cmds = host.subscriber_buffered::<BaseCommand>(4).unwrap();

    // No credentials, then a wrong password: neither appears, nothing it sends arrives.
    let wrong = secrets("wrong", "satellite:guess\n");
    for intruder in [None, creds("satellite", "guess", &wrong)] {
        let remote = end(Side::Remote, port, intruder);
        assert!(!host.wait_peer(Duration::from_secs(3)).unwrap());
        let p = remote.publisher::<BaseCommand>().unwrap();
        for tick in 0..10 {
            p.send(&BaseCommand {
                tick,
                f_b: [1e3; 6],
                ..Default::default()
            })
            .unwrap();
        }
        std::thread::sleep(Duration::from_millis(300));
        assert_eq!(cmds.drain(|_| {}).unwrap(), 0);
        assert_eq!(host.report().received, 0);
        remote.close();
    }

    // With them: it joins and its command arrives.
    let remote = end(Side::Remote, port, creds("satellite", "s-secret", &dict));
    assert!(host.wait_peer(Duration::from_secs(10)).unwrap());
    assert!(remote.wait_peer(Duration::from_secs(10)).unwrap());
    remote
        .publisher::<BaseCommand>()
        .unwrap()
        .send(&BaseCommand {
            tick: 3,
            ..Default::default()
        })
        .unwrap();
    let mut seen = 0;
    let mut got = None;
    for _ in 0..100 {
        seen = host
            .wait_activity(seen, Duration::from_millis(100))
            .unwrap();
        got = cmds.latest().unwrap();
        if got.is_some() {
            break;
        }
    }
    assert_eq!(got.map(|c| c.tick), Some(3));
    let _ = std::fs::remove_file(dict);
    let _ = std::fs::remove_file(wrong);
}
