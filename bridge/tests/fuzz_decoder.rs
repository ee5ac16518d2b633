//! The decoder's fuzz target as property tests (they run under `cargo test`): random bytes and
//! random mutations of valid packets never panic, and whatever the decoder accepts is exactly a
//! valid packet (it encodes back to the same bytes).

#![allow(clippy::unwrap_used)]

use bridge::wire::{self, Header, MAX_LEN};
use bridge::{CommandMsg, Gate, Packet, Payload, StateMsg};
use proptest::prelude::*;
use std::net::SocketAddr;

fn finite() -> impl Strategy<Value = f64> {
    -1e6..1e6f64
}

fn state_msg() -> impl Strategy<Value = StateMsg> {
    (
        any::<u64>(),
        finite(),
        any::<u32>(),
        1..=wire::MAX_JOINTS as u32,
        prop::array::uniform16(finite()),
        prop::array::uniform16(finite()),
        prop::array::uniform6(finite()),
    )
        .prop_map(|(tick, t_s, status, n_joints, q, dq, pc)| StateMsg {
            tick,
            t_s,
            status,
            n_joints,
            q,
            dq,
            pc_applied: pc,
            base_quat: [1.0, 0.0, 0.0, 0.0],
            ..StateMsg::default()
        })
}

fn command_msg() -> impl Strategy<Value = CommandMsg> {
    (
        any::<u64>(),
        1..=wire::MAX_JOINTS as u32,
        prop::array::uniform16(finite()),
        prop::array::uniform6(finite()),
    )
        .prop_map(|(t, n_joints, tau, w)| CommandMsg {
            arm_state_tick: t,
            base_state_tick: t / 2,
            n_joints,
            tau,
            base_wrench: w,
            pc_wrench: w,
        })
}

fn packet() -> impl Strategy<Value = Packet> {
    (
        any::<[u64; 4]>(),
        prop_oneof![
            state_msg().prop_map(Payload::State),
            command_msg().prop_map(Payload::Command),
            (any::<u32>(), any::<u64>())
                .prop_map(|(reason, last_tick)| Payload::Stop(wire::StopMsg { reason, last_tick }))
        ],
    )
        .prop_map(|([seq, a, b, c], payload)| Packet {
            header: Header {
                magic: wire::MAGIC,
                version: wire::VERSION,
                seq,
                send_ns: a,
                echo_send_ns: b,
                echo_recv_ns: c,
            },
            payload,
        })
}

fn encode(p: &Packet) -> Vec<u8> {
    let mut buf = [0u8; MAX_LEN];
    let n = wire::encode(p, &mut buf).unwrap();
    buf[..n].to_vec()
}

/// A decoded packet must be exactly what its bytes say.
fn only_valid(bytes: &[u8]) {
    if let Ok(p) = wire::decode(bytes) {
        assert_eq!(
            encode(&p),
            bytes,
            "accepted bytes that are not a valid packet"
        );
    }
}

#[derive(Clone, Debug)]
enum Mutation {
    Flip(usize, u8),
    Set(usize, u8),
    Truncate(usize),
    Extend(Vec<u8>),
    Swap(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1..=255u8).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Set(i, b)),
        any::<usize>().prop_map(Mutation::Truncate),
        prop::collection::vec(any::<u8>(), 1..64).prop_map(Mutation::Extend),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Mutation::Swap(i, j)),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let n = bytes.len().max(1);
    match m {
        Mutation::Flip(i, b) => {
            if let Some(x) = bytes.get_mut(i % n) {
                *x ^= b;
            }
        }
        Mutation::Set(i, b) => {
            if let Some(x) = bytes.get_mut(i % n) {
                *x = *b;
            }
        }
        Mutation::Truncate(i) => bytes.truncate(i % n),
        Mutation::Extend(v) => bytes.extend_from_slice(v),
        Mutation::Swap(i, j) => {
            if !bytes.is_empty() {
                bytes.swap(i % n, j % n);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_bytes_never_panic_and_are_never_accepted(bytes in prop::collection::vec(any::<u8>(), 0..700)) {
        only_valid(&bytes);
        prop_assert!(wire::decode(&bytes).is_err());
    }

    #[test]
    fn random_bytes_behind_a_valid_header_are_rejected(
        tail in prop::collection::vec(any::<u8>(), 0..400),
        version in any::<bool>(),
    ) {
        let mut bytes = b"SBRG".to_vec();
        bytes.extend_from_slice(&(if version { wire::VERSION } else { 7 }).to_le_bytes());
        bytes.extend_from_slice(&tail);
        only_valid(&bytes);
    }

    #[test]
    fn valid_packets_round_trip(p in packet()) {
        let b = encode(&p);
        prop_assert_eq!(wire::decode(&b), Ok(p));
    }

    #[test]
    fn mutated_packets_never_panic_and_only_valid_ones_pass(
        p in packet(),
        ms in prop::collection::vec(mutation(), 1..4),
    ) {
        let original = encode(&p);
        let mut b = original.clone();
        for m in &ms {
            apply(&mut b, m);
        }
        only_valid(&b);
        if b != original {
            prop_assert!(wire::decode(&b).is_err(), "a mutated packet was accepted");
        }
        // And through the gate: a mutation never gets in, the original does.
        let from = SocketAddr::from(([127, 0, 0, 1], 1));
        let kind = p.payload.kind();
        let mut g = Gate::new(kind, from);
        if b != original {
            prop_assert!(g.accept(&b, from, 0).is_err());
        }
        prop_assert!(g.accept(&original, from, 0).is_ok() || b == original);
    }
}
