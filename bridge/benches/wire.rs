//! The bridge's per-cycle cost: encode a packet, decode it, one full cycle of the bridge side
//! (encode and send a command, receive and check a state) over loopback UDP, and the delay
//! compensation's roll-out over a 10-period round trip (5 ms each way at 1 kHz).

#![allow(clippy::unwrap_used)]

use bridge::wire::{self, Header, MAX_LEN};
use bridge::{CommandMsg, Kind, Link, Packet, Payload, StateMsg};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn state() -> Packet {
    Packet {
        header: Header {
            magic: wire::MAGIC,
            version: wire::VERSION,
            seq: 12345,
            send_ns: 1,
            echo_send_ns: 2,
            echo_recv_ns: 3,
        },
        payload: Payload::State(StateMsg {
            tick: 12345,
            t_s: 12.345,
            n_joints: 7,
            base_quat: [1.0, 0.0, 0.0, 0.0],
            q: messages::joint_array(&[0.1, 0.6, -0.2, -1.1, 0.3, 0.7, -0.4]),
            ..StateMsg::default()
        }),
    }
}

fn bench(c: &mut Criterion) {
    let p = state();
    let mut buf = [0u8; MAX_LEN];
    c.bench_function("encode_state", |b| {
        b.iter(|| wire::encode(black_box(&p), &mut buf).unwrap())
    });
    let n = wire::encode(&p, &mut buf).unwrap();
    c.bench_function("decode_state", |b| {
        b.iter(|| wire::decode(black_box(&buf[..n])).unwrap())
    });

    // Both ends on loopback in this thread: one full exchange is what one period costs the
    // bridge (encode + send a command, receive + check a state) plus the same at the hardware.
    let port = || {
        std::net::UdpSocket::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
    };
    let (a, h) = (port(), port());
    let mut bridge = Link::bind(a, h, Kind::State, 0, 1).unwrap();
    let mut hw = Link::bind(h, a, Kind::Command, 0, 1).unwrap();
    let mut t = 0u64;
    c.bench_function("exchange_udp_loopback_both_ends", |b| {
        b.iter(|| {
            t += 1;
            bridge.send(
                Payload::Command(CommandMsg {
                    n_joints: 7,
                    ..CommandMsg::default()
                }),
                t,
            );
            let c = loop {
                if let Some(p) = hw.recv(t) {
                    break p;
                }
            };
            hw.send(
                Payload::State(StateMsg {
                    n_joints: 7,
                    ..StateMsg::default()
                }),
                t,
            );
            let s = loop {
                if let Some(p) = bridge.recv(t) {
                    break p;
                }
            };
            black_box((c, s))
        })
    });
    assert_eq!(bridge.counts().rejected(), 0);

    // One prediction per period: ten RK4 steps of the paper robot under the commands in flight.
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/satellite_lwr.urdf");
    let model = model::Model::from_urdf_file(
        urdf,
        &model::ModelOptions::accepting(&[model::PAPER_LINK_4]),
    )
    .unwrap();
    let mut measured =
        plant::PlantUnit::new(model.clone(), plant::RobotState::rest(&model), 1e-3, true).message();
    measured.q = messages::joint_array(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let mut pred = bridge::Predictor::new(model, 1e-3, 50);
    let tau = CommandMsg {
        n_joints: 7,
        tau: messages::joint_array(&[1.0, -2.0, 0.5, 1.5, -0.3, 0.2, 0.1]),
        ..CommandMsg::default()
    };
    let mut n = 100u64;
    for p in 0..n {
        pred.sent(1000 + p, p, tau);
    }
    c.bench_function("predict_10_periods", |b| {
        b.iter(|| {
            // Each call a new tick, the echo ten periods back: a 10-step roll-out.
            measured.tick = n;
            pred.sent(1000 + n, n, tau);
            let out = pred.predict(&measured, 1000 + n - 10, 0, n + 1).unwrap();
            n += 1;
            black_box(out)
        })
    });
    assert_eq!(pred.stats().horizon_max_periods, 10);
}

criterion_group!(benches, bench);
criterion_main!(benches);
