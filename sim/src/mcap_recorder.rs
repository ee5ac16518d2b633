//! The MCAP recording: the periods of the CSV recording again, as one channel per topic of the
//! stack, so that Foxglove (or the `mcap` command-line tool) shows a run as the nodes saw it.
//!
//! Messages are JSON (`message_encoding = "json"`) described by a JSON Schema per channel
//! (`schema encoding = "jsonschema"`): Foxglove plots any numeric field of them without a
//! plugin. Log and publish times are the simulated time `t_s` in nanoseconds, so sim, lock-step
//! and real-time runs of a scenario line up on the same time axis. JSON has no NaN or infinity:
//! a non-finite number (the period that trips the divergence guard) is written as `null`.
//!
//! The text is written by hand into one reused buffer: no allocation per period.

use crate::Tick;
use mcap::records::MessageHeader;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// What a field of a message is, for its JSON Schema.
#[derive(Clone, Copy)]
enum Kind {
    Int,
    Num,
    Arr(usize),
}

/// One channel: its topic, the schema title, and its fields in the order they are written.
struct Topic {
    topic: &'static str,
    schema: &'static str,
    fields: &'static [(&'static str, Kind, &'static str)],
}

use Kind::{Arr, Int, Num};

/// The channels, in the order of their ids. The writers below follow these field lists; the
/// tests check each message against its schema.
const TOPICS: [Topic; 5] = [
    Topic {
        topic: "/plant/state",
        schema: "satbot.PlantState",
        fields: &[
            ("tick", Int, "fast period k"),
            ("t_s", Num, "simulated time (s)"),
            ("base_pos", Arr(3), "base centre of mass in world (m)"),
            (
                "base_quat",
                Arr(4),
                "base orientation [w, x, y, z], base to world",
            ),
            ("q", Arr(7), "joint angles (rad)"),
            ("base_vel", Arr(3), "base linear velocity, world (m/s)"),
            ("base_omega", Arr(3), "base angular velocity, world (rad/s)"),
            ("dq", Arr(7), "joint rates (rad/s)"),
            (
                "base_wrench",
                Arr(6),
                "wrench on the base over the period, PC included [N x3, N m x3]",
            ),
            ("pc_applied", Arr(6), "PC part of base_wrench"),
            (
                "e_true",
                Arr(6),
                "true energy absorbed through the base port since the start, per dof (J), \
                 the plant's RK4 integral of -base_wrench . twist; null: not measured",
            ),
        ],
    },
    Topic {
        topic: "/arm_ctrl/command",
        schema: "satbot.ArmCommand",
        fields: &[
            ("tick", Int, "period of the command"),
            ("state_tick", Int, "period of the state it answers"),
            ("tau", Arr(7), "joint torques (N m), eq. 7"),
            ("f_m", Arr(6), "end-effector wrench (N, N m), eq. 15"),
            ("ee_pos", Arr(3), "end-effector position in world (m)"),
        ],
    },
    Topic {
        topic: "/base_ctrl/command",
        schema: "satbot.BaseCommand",
        fields: &[
            ("tick", Int, "period of the command"),
            ("state_tick", Int, "period of the state it answers"),
            (
                "f_b",
                Arr(6),
                "base controller wrench F_b (N, N m), eq. 16, held",
            ),
            ("f_pc", Arr(6), "PC wrench added at the slow rate (N, N m)"),
        ],
    },
    Topic {
        topic: "/passivity/command",
        schema: "satbot.PcCommand",
        fields: &[
            ("tick", Int, "period of the command"),
            ("state_tick", Int, "period of the state it answers"),
            ("f_pc", Arr(6), "PC wrench F_pc (N, N m), eq. 21"),
            ("e_obs", Arr(6), "observed energy per dof (J), eq. 19"),
            (
                "beta",
                Arr(6),
                "variable damping (N s/m x3, N m s/rad x3), eq. 20",
            ),
        ],
    },
    Topic {
        topic: "/errors",
        schema: "satbot.Errors",
        fields: &[
            ("t_s", Num, "simulated time (s)"),
            (
                "base_pos",
                Arr(3),
                "desired minus actual base position, world (m)",
            ),
            (
                "base_ypr",
                Arr(3),
                "base orientation error, yaw/pitch/roll of R_d R^T (rad)",
            ),
            ("base_pos_norm", Num, "norm of base_pos (m)"),
            (
                "ee_pos",
                Arr(3),
                "desired minus actual end-effector position, world (m)",
            ),
            ("ee_ypr", Arr(3), "end-effector orientation error (rad)"),
            ("ee_pos_norm", Num, "norm of ee_pos (m)"),
            ("kinetic_energy", Num, "kinetic energy of the robot (J)"),
            (
                "arm_cmd_age_ticks",
                Num,
                "periods since the arm command the plant holds was sent (-1: none yet)",
            ),
            ("base_cmd_age_ticks", Num, "the same for the base command"),
            ("pc_cmd_age_ticks", Num, "the same for the PC command"),
            (
                "safe_state_mask",
                Int,
                "inputs in the safe state: bit 0 arm, 1 base, 2 passivity",
            ),
        ],
    },
];

/// The topics of the recording, in channel order.
pub fn mcap_topics() -> [&'static str; 5] {
    TOPICS.map(|t| t.topic)
}

/// The JSON Schema of a topic's messages (built once, at start-up).
fn json_schema(t: &Topic) -> serde_json::Value {
    let mut props = serde_json::Map::new();
    for &(name, kind, what) in t.fields {
        let number = serde_json::json!({ "type": ["number", "null"] });
        let v = match kind {
            Int => serde_json::json!({ "type": "integer", "minimum": 0, "description": what }),
            Num => serde_json::json!({ "type": ["number", "null"], "description": what }),
            Arr(n) => serde_json::json!({
                "type": "array", "items": number, "minItems": n, "maxItems": n,
                "description": what,
            }),
        };
        props.insert(name.to_string(), v);
    }
    let required: Vec<&str> = t.fields.iter().map(|f| f.0).collect();
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": t.schema,
        "type": "object",
        "properties": props,
        "required": required,
        "additionalProperties": false,
    })
}

/// Why the MCAP recording failed.
#[derive(Debug, thiserror::Error)]
pub enum McapRecordError {
    #[error("{0}")]
    Mcap(#[from] mcap::McapError),
    #[error("schema: {0}")]
    Schema(#[from] serde_json::Error),
    #[error("{0}")]
    Thread(String),
}

/// Writes one JSON object into a reused buffer.
struct Json<'a> {
    out: &'a mut Vec<u8>,
    ryu: ryu::Buffer,
    first: bool,
}

impl<'a> Json<'a> {
    fn start(out: &'a mut Vec<u8>) -> Self {
        out.clear();
        out.push(b'{');
        Self {
            out,
            ryu: ryu::Buffer::new(),
            first: true,
        }
    }

    fn key(&mut self, k: &str) {
        if !self.first {
            self.out.push(b',');
        }
        self.first = false;
        self.out.push(b'"');
        self.out.extend_from_slice(k.as_bytes());
        self.out.extend_from_slice(b"\":");
    }

    fn value(&mut self, v: f64) {
        if v.is_finite() {
            self.out
                .extend_from_slice(self.ryu.format_finite(v).as_bytes());
        } else {
            self.out.extend_from_slice(b"null");
        }
    }

    fn int(&mut self, k: &str, v: u64) {
        self.key(k);
        self.out.extend_from_slice(itoa_buf(v).as_bytes());
    }

    fn num(&mut self, k: &str, v: f64) {
        self.key(k);
        self.value(v);
    }

    fn arr(&mut self, k: &str, v: &[f64]) {
        self.key(k);
        self.out.push(b'[');
        for (i, &x) in v.iter().enumerate() {
            if i > 0 {
                self.out.push(b',');
            }
            self.value(x);
        }
        self.out.push(b']');
    }

    fn end(self) {
        self.out.push(b'}');
    }
}

/// Decimal digits of `v` on the stack.
fn itoa_buf(mut v: u64) -> StackStr {
    let mut s = StackStr {
        buf: [0; 20],
        start: 20,
    };
    loop {
        s.start -= 1;
        s.buf[s.start] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    s
}

struct StackStr {
    buf: [u8; 20],
    start: usize,
}

impl StackStr {
    fn as_bytes(&self) -> &[u8] {
        &self.buf[self.start..]
    }
}

/// Writes ticks as MCAP messages, every `every`-th period, one message per channel.
pub struct McapRecorder<W: Write + Seek> {
    writer: mcap::Writer<W>,
    channels: [u16; 5],
    every: u64,
    sequence: u32,
    buf: Vec<u8>,
}

impl<W: Write + Seek> McapRecorder<W> {
    /// Starts the file: header, schemas and channels. zstd level 1 chunks of 256 KiB,
    /// compressed on the writing thread (no zstd worker threads beside the 1 kHz loops). Level 1
    /// against the default 3, measured on the 60 s paper scenario: 44 MB instead of 49 MB, and
    /// about 0.3 s less CPU; lz4 was no faster and made 83 MB; no compression, 150 MB.
    pub fn new(out: W, every: u32) -> Result<Self, McapRecordError> {
        let options = mcap::WriteOptions::new()
            .library(concat!("satbot-sim/", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            .compression_threads(0)
            .chunk_size(Some(256 * 1024));
        let mut writer = options.create(out)?;
        let mut channels = [0; 5];
        for (id, t) in channels.iter_mut().zip(&TOPICS) {
            let schema = serde_json::to_vec(&json_schema(t))?;
            let sid = writer.add_schema(t.schema, "jsonschema", &schema)?;
            *id = writer.add_channel(sid, t.topic, "json", &BTreeMap::new())?;
        }
        Ok(Self {
            writer,
            channels,
            every: u64::from(every.max(1)),
            sequence: 0,
            buf: Vec::with_capacity(4096),
        })
    }

    pub fn record(&mut self, t: &Tick) -> Result<(), McapRecordError> {
        if !t.state.tick.is_multiple_of(self.every) {
            return Ok(());
        }
        let ns = if t.state.t_s.is_finite() && t.state.t_s > 0.0 {
            (t.state.t_s * 1e9).round() as u64
        } else {
            0
        };
        for (i, &channel_id) in self.channels.iter().enumerate() {
            write_message(i, t, &mut self.buf);
            let header = MessageHeader {
                channel_id,
                sequence: self.sequence,
                log_time: ns,
                publish_time: ns,
            };
            self.writer.write_to_known_channel(&header, &self.buf)?;
        }
        self.sequence = self.sequence.wrapping_add(1);
        Ok(())
    }

    /// Writes the last chunk, the summary (schemas, channels, statistics) and the chunk and
    /// message indexes, then the footer: the file is complete and seekable.
    pub fn finish(mut self) -> Result<W, McapRecordError> {
        self.writer.finish()?;
        let mut out = self.writer.into_inner();
        out.flush().map_err(mcap::McapError::from)?;
        Ok(out)
    }
}

/// The JSON text of channel `i` (in [`TOPICS`] order) for period `t`.
fn write_message(i: usize, t: &Tick, buf: &mut Vec<u8>) {
    let s = &t.state;
    let mut j = Json::start(buf);
    match i {
        0 => {
            j.int("tick", s.tick);
            j.num("t_s", s.t_s);
            j.arr("base_pos", &s.base_pos);
            j.arr("base_quat", &s.base_quat);
            j.arr("q", &s.q);
            j.arr("base_vel", &s.base_vel);
            j.arr("base_omega", &s.base_omega);
            j.arr("dq", &s.dq);
            j.arr("base_wrench", &t.base_wrench);
            j.arr("pc_applied", &t.pc_applied);
            j.arr("e_true", &t.e_true.unwrap_or([f64::NAN; 6]));
        }
        1 => {
            j.int("tick", t.arm.tick);
            j.int("state_tick", t.arm.state_tick);
            j.arr("tau", &t.arm.tau);
            j.arr("f_m", &t.arm.f_m);
            j.arr("ee_pos", &t.arm.ee_pos);
        }
        2 => {
            j.int("tick", t.base.tick);
            j.int("state_tick", t.base.state_tick);
            j.arr("f_b", &t.base.f_b);
            j.arr("f_pc", &t.base.f_pc);
        }
        3 => {
            j.int("tick", t.pc.tick);
            j.int("state_tick", t.pc.state_tick);
            j.arr("f_pc", &t.pc.f_pc);
            j.arr("e_obs", &t.pc.e_obs);
            j.arr("beta", &t.pc.beta);
        }
        _ => {
            j.num("t_s", s.t_s);
            j.arr("base_pos", t.base_err.pos.as_slice());
            j.arr("base_ypr", &t.base_err.ypr);
            j.num("base_pos_norm", t.base_err.pos.norm());
            j.arr("ee_pos", t.ee_err.pos.as_slice());
            j.arr("ee_ypr", &t.ee_err.ypr);
            j.num("ee_pos_norm", t.ee_err.pos.norm());
            j.num("kinetic_energy", t.kinetic_energy);
            j.num("arm_cmd_age_ticks", t.cmd_age[0] as f64);
            j.num("base_cmd_age_ticks", t.cmd_age[1] as f64);
            j.num("pc_cmd_age_ticks", t.cmd_age[2] as f64);
            j.int("safe_state_mask", u64::from(t.safe_mask));
        }
    }
    j.end();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_print_like_display() {
        for v in [0, 7, 10, 999, 1_000_000, u64::MAX] {
            assert_eq!(itoa_buf(v).as_bytes(), v.to_string().as_bytes());
        }
    }

    #[test]
    fn non_finite_numbers_become_null_and_the_text_stays_json() {
        let mut buf = Vec::new();
        let mut j = Json::start(&mut buf);
        j.num("a", f64::NAN);
        j.arr("b", &[1.5, f64::INFINITY, -0.0]);
        j.int("c", 3);
        j.end();
        let v: serde_json::Value = serde_json::from_slice(&buf).unwrap();
        assert!(v["a"].is_null() && v["b"][1].is_null());
        assert_eq!(v["b"][0], 1.5);
        assert_eq!(v["c"], 3);
    }
}
