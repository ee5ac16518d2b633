//! The worked example of `docs/hardware_contract.md` (section 12), byte for byte: the packets
//! the document describes, encoded by the code, must be the hex the document shows, and the
//! document's hex must decode to them. A third party writes their encoder against that hex.

#![allow(clippy::unwrap_used)]

use bridge::wire::{self, CommandMsg, Header, Packet, Payload, StateMsg, StopMsg};

fn header(seq: u64, send_ns: u64, echo_send_ns: u64, echo_recv_ns: u64) -> Header {
    Header {
        magic: wire::MAGIC,
        version: wire::VERSION,
        seq,
        send_ns,
        echo_send_ns,
        echo_recv_ns,
    }
}

/// The three packets of the example, as the document's text describes them.
fn packets() -> [(&'static str, Packet); 3] {
    let state = Packet {
        header: header(1001, 2_000_000_000, 5_000_450_000, 2_000_000_000),
        payload: Payload::State(StateMsg {
            tick: 1000,
            t_s: 1.0,
            status: 0,
            n_joints: 7,
            base_pos: [0.1, -0.05, 0.02],
            base_quat: [1.0, 0.0, 0.0, 0.0],
            q: messages::joint_array(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]),
            base_vel: [0.001, 0.0, 0.0],
            base_omega: [0.0, 0.0, 0.002],
            dq: messages::joint_array(&[0.01, -0.02, 0.0, 0.03, 0.0, -0.01, 0.0]),
            pc_applied: [0.0; 6],
            base_applied: [-60.0, 30.0, -30.0, -12.0, 5.0, -4.0],
        }),
    };
    let command = Packet {
        header: header(5001, 5_001_450_000, 2_000_000_000, 5_000_912_345),
        payload: Payload::Command(CommandMsg {
            arm_state_tick: 1000,
            base_state_tick: 1000,
            n_joints: 7,
            tau: messages::joint_array(&[12.0, -3.5, 0.25, 8.0, 0.0, -1.5, 0.125]),
            base_wrench: [-60.0, 30.0, -30.0, -12.0, 5.0, -4.0],
            pc_wrench: [0.0; 6],
        }),
    };
    let stop = Packet {
        header: header(65_002, 65_000_800_000, 61_000_000_000, 65_000_300_000),
        payload: Payload::Stop(StopMsg {
            reason: bridge::StopReason::Finished.code(),
            last_tick: 60_000,
        }),
    };
    [("state", state), ("command", command), ("stop", stop)]
}

/// Rows of 16 bytes, each with its offset: `0000  53 42 ...`.
fn hex(bytes: &[u8]) -> String {
    bytes
        .chunks(16)
        .enumerate()
        .map(|(i, row)| {
            let b: Vec<String> = row.iter().map(|x| format!("{x:02x}")).collect();
            format!("{:04x}  {}", i * 16, b.join(" "))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The bytes of the ```text block after `<!-- hex:NAME -->` in the document.
fn doc_bytes(doc: &str, name: &str) -> Option<Vec<u8>> {
    let at = doc.find(&format!("<!-- hex:{name} -->"))?;
    let rest = &doc[at..];
    let start = rest.find("```text\n")? + 8;
    let end = start + rest[start..].find("```")?;
    let mut out = Vec::new();
    for line in rest[start..end].lines() {
        for tok in line.split_whitespace().skip(1) {
            out.push(u8::from_str_radix(tok, 16).ok()?);
        }
    }
    Some(out)
}

#[test]
fn the_documents_example_is_what_the_code_sends() {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/hardware_contract.md"
    ))
    .unwrap();
    let mut wrong = Vec::new();
    for (name, p) in packets() {
        let mut buf = [0u8; wire::MAX_LEN];
        let n = wire::encode(&p, &mut buf).unwrap();
        let ours = &buf[..n];
        match doc_bytes(&doc, name) {
            Some(theirs) if theirs == ours => {
                assert_eq!(wire::decode(&theirs).unwrap(), p, "{name}");
            }
            _ => wrong.push(format!("<!-- hex:{name} -->\n```text\n{}\n```", hex(ours))),
        }
    }
    assert!(
        wrong.is_empty(),
        "the document's hex differs from the code's; the code encodes:\n{}",
        wrong.join("\n")
    );
}
