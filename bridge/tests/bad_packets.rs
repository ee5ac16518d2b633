//! Every kind of bad datagram, through the gate the bridge and the emulator put in front of
//! their consumers: each is rejected, counted under its own name, and only the valid packets
//! come out.

#![allow(clippy::unwrap_used)]

use bridge::wire::{self, Header, MAX_LEN};
use bridge::{CommandMsg, Gate, Kind, LinkCounts, Packet, Payload, StateMsg, WINDOW};
use std::net::SocketAddr;

fn hw() -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], 47211))
}

fn state(seq: u64) -> Vec<u8> {
    let p = Packet {
        header: Header {
            magic: wire::MAGIC,
            version: wire::VERSION,
            seq,
            send_ns: seq * 1_000_000,
            ..Header::default()
        },
        payload: Payload::State(StateMsg {
            tick: seq,
            n_joints: 7,
            base_quat: [1.0, 0.0, 0.0, 0.0],
            ..StateMsg::default()
        }),
    };
    let mut buf = [0u8; MAX_LEN];
    let n = wire::encode(&p, &mut buf).unwrap();
    buf[..n].to_vec()
}

fn reseal(body: &[u8]) -> Vec<u8> {
    let mut v = body.to_vec();
    v.extend_from_slice(&crc32fast::hash(body).to_le_bytes());
    v
}

#[test]
fn each_bad_kind_is_rejected_and_counted_and_valid_ones_pass() {
    let mut g = Gate::new(Kind::State, hw());
    let mut passed = Vec::new();
    let mut feed = |g: &mut Gate, b: &[u8], from: SocketAddr| {
        if let Ok(p) = g.accept(b, from, 0) {
            passed.push(p.header.seq);
        }
    };
    feed(&mut g, &state(1), hw()); // valid
    feed(&mut g, &state(1)[..20], hw()); // short
    let mut big = state(2);
    big.resize(MAX_LEN + 1, 0xAA);
    feed(&mut g, &big, hw()); // oversized
    let mut m = state(2);
    m[1] ^= 0xFF;
    feed(&mut g, &m, hw()); // bad magic
    let mut v = state(2);
    v[4..6].copy_from_slice(&(wire::VERSION + 1).to_le_bytes());
    feed(&mut g, &v, hw()); // wrong version
    let mut c = state(2);
    c[100] ^= 0x10;
    feed(&mut g, &c, hw()); // garbled on the line: checksum
    let mut k = state(2);
    let n = k.len() - 4;
    k[38..42].copy_from_slice(&9u32.to_le_bytes());
    feed(&mut g, &reseal(&k[..n]), hw()); // garbled content, valid checksum
    let mut nan = state(2);
    nan[wire::HEADER_LEN + 8..wire::HEADER_LEN + 16].copy_from_slice(&f64::INFINITY.to_le_bytes());
    feed(&mut g, &reseal(&nan[..n]), hw()); // non-finite
    let cmd = {
        let p = Packet {
            header: Header {
                magic: wire::MAGIC,
                version: wire::VERSION,
                seq: 2,
                ..Header::default()
            },
            payload: Payload::Command(CommandMsg {
                n_joints: 7,
                ..CommandMsg::default()
            }),
        };
        let mut buf = [0u8; MAX_LEN];
        let n = wire::encode(&p, &mut buf).unwrap();
        buf[..n].to_vec()
    };
    feed(&mut g, &cmd, hw()); // wrong kind
    feed(&mut g, &state(2), SocketAddr::from(([127, 0, 0, 1], 9))); // wrong source
    feed(&mut g, &state(3), hw()); // valid
    feed(&mut g, &state(3), hw()); // duplicate
    feed(&mut g, &state(5), hw()); // valid (4 lost)
    feed(&mut g, &state(4), hw()); // out of order (late)
    feed(&mut g, &state(5 + WINDOW), hw()); // valid
    feed(&mut g, &state(3), hw()); // replayed (older than the window)
    assert_eq!(passed, vec![1, 3, 5, 5 + WINDOW]);
    let expected = LinkCounts {
        accepted: 4,
        short: 1,
        oversized: 1,
        bad_magic: 1,
        bad_version: 1,
        bad_checksum: 1,
        garbled: 1,
        non_finite: 1,
        wrong_kind: 1,
        wrong_source: 1,
        duplicate: 1,
        out_of_order: 1,
        replayed: 1,
        ..LinkCounts::default()
    };
    assert_eq!(g.counts, expected);
    assert_eq!(g.counts.rejected(), 12);
}
