//! The wire format between the bridge and the hardware, version [`VERSION`].
//!
//! One UDP datagram is one packet: a fixed-layout header, one payload, and a CRC-32 of
//! everything before it. Encoded with bincode 2 (serde) in little-endian fixed-width integers,
//! so every field sits at a fixed offset and a packet of each kind has one exact length
//! ([`STATE_LEN`], [`COMMAND_LEN`]); an implementation in any language can follow the table in
//! `docs/hardware_contract.md` without bincode.
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | `magic` = [`MAGIC`] |
//! | 4 | 2 | `version` = [`VERSION`] |
//! | 6 | 8 | `seq`: the sender's packet counter, +1 per packet sent |
//! | 14 | 8 | `send_ns`: the sender's clock when it produced the packet (ns) |
//! | 22 | 8 | `echo_send_ns`: `send_ns` of the newest packet the sender accepted from its peer |
//! | 30 | 8 | `echo_recv_ns`: the sender's clock when it received that packet (ns) |
//! | 38 | 4 | payload kind: 0 = [`StateMsg`], 1 = [`CommandMsg`], 2 = [`StopMsg`] |
//! | 42 | n | the payload, its fields in order, `u64`/`u32` and `f64` little endian |
//! | 42 + n | 4 | CRC-32 (IEEE) of bytes `0 .. 42 + n` |
//!
//! The echo stamps give the round trip without synchronised clocks: a receiver at time `t4`
//! measures `(t4 - echo_send_ns) - (send_ns - echo_recv_ns)`.
//!
//! Decoding never panics and never allocates; every rejection is a [`WireError`] variant, so a
//! link can count each kind. The CRC catches corruption, not an attacker: it is no
//! authentication (see the contract document).

use serde::{Deserialize, Serialize};

/// "SBRG" read as a little-endian `u32`: the first four bytes of every packet are `S B R G`.
pub const MAGIC: u32 = u32::from_le_bytes(*b"SBRG");
/// Bumped on any change of layout or meaning; a peer of another version is rejected. Version 2
/// added the stop packet ([`StopMsg`]) and the [`STATUS_STOPPED`] bit; version 3 the state's
/// [`StateMsg::base_applied`]; version 4 the joint count (`n_joints`) and room for
/// [`messages::MAX_JOINTS`] joints in the state and the command.
pub const VERSION: u16 = 4;
/// Joint slots of a state or a command packet: the first `n_joints` are the robot's, the rest
/// are sent as zero and ignored.
pub const MAX_JOINTS: usize = messages::MAX_JOINTS;
/// Header plus payload kind: where the payload starts.
pub const HEADER_LEN: usize = 42;
const CRC_LEN: usize = 4;
/// The smallest datagram that can be a packet (an empty payload); anything shorter is `Short`.
pub const MIN_LEN: usize = HEADER_LEN + CRC_LEN;
/// Exact length of a state packet.
pub const STATE_LEN: usize = HEADER_LEN + StateMsg::LEN + CRC_LEN;
/// Exact length of a command packet.
pub const COMMAND_LEN: usize = HEADER_LEN + CommandMsg::LEN + CRC_LEN;
/// Exact length of a stop packet.
pub const STOP_LEN: usize = HEADER_LEN + StopMsg::LEN + CRC_LEN;
/// The largest packet of this version; a receive buffer one byte longer detects oversized
/// datagrams (the kernel truncates to the buffer).
pub const MAX_LEN: usize = if STATE_LEN > COMMAND_LEN {
    STATE_LEN
} else {
    COMMAND_LEN
};

/// Status bit of [`StateMsg::status`]: the link watchdog has put the robot into its safe state
/// (commands are being ignored).
pub const STATUS_SAFE: u32 = 1;
/// Status bit: no command received yet since power-up; the robot holds still.
pub const STATUS_WAITING: u32 = 2;
/// Status bit: a stop packet arrived; the robot holds its safe state (with [`STATUS_SAFE`])
/// and ignores commands until it is reset. A state with this bit acknowledges the stop.
pub const STATUS_STOPPED: u32 = 4;

/// The robot's measured state, hardware to bridge, once per `T_m`. World frame, SI units, the
/// conventions of `messages::PlantState` (which this maps onto one to one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StateMsg {
    /// The hardware's period counter (`T_m`), 0 at the first period it integrates.
    pub tick: u64,
    /// `tick * T_m` (s).
    pub t_s: f64,
    /// [`STATUS_SAFE`], [`STATUS_WAITING`].
    pub status: u32,
    /// The robot's actuated joints, `1..=MAX_JOINTS` (checked by [`decode`]; the bridge
    /// checks it against the scenario's robot).
    pub n_joints: u32,
    /// Base centre of mass in world (m).
    pub base_pos: [f64; 3],
    /// Base orientation, base to world, `[w, x, y, z]`.
    pub base_quat: [f64; 4],
    /// Joint angles (rad; m for a prismatic joint), `n_joints` of them, then zeros.
    pub q: [f64; MAX_JOINTS],
    /// Base centre-of-mass velocity in world (m/s).
    pub base_vel: [f64; 3],
    /// Base angular velocity in world (rad/s).
    pub base_omega: [f64; 3],
    /// Joint rates (rad/s; m/s), `n_joints` of them, then zeros.
    pub dq: [f64; MAX_JOINTS],
    /// Passivity-controller wrench that acted on the base over the last period (N, N m).
    pub pc_applied: [f64; 6],
    /// Base-controller wrench (without the PC's) that acted on the base over the last period
    /// (N, N m), as the actuators held it.
    pub base_applied: [f64; 6],
}

impl StateMsg {
    /// Encoded size: `tick`, `t_s`, `status`, `n_joints`, `25 + 2 MAX_JOINTS` `f64`.
    pub const LEN: usize = 8 + 8 + 4 + 4 + (25 + 2 * MAX_JOINTS) * 8;

    pub fn from_plant(s: &messages::PlantState, status: u32) -> Self {
        Self {
            tick: s.tick,
            t_s: s.t_s,
            status,
            n_joints: s.joints() as u32,
            base_pos: s.base_pos,
            base_quat: s.base_quat,
            q: s.q,
            base_vel: s.base_vel,
            base_omega: s.base_omega,
            dq: s.dq,
            pc_applied: s.pc_applied,
            base_applied: s.base_applied,
        }
    }

    /// The bus message (`stamp_ns` is the publisher's to set).
    pub fn to_plant(&self) -> messages::PlantState {
        messages::PlantState {
            tick: self.tick,
            stamp_ns: 0,
            t_s: self.t_s,
            n_joints: u64::from(self.n_joints),
            base_pos: self.base_pos,
            base_quat: self.base_quat,
            q: self.q,
            base_vel: self.base_vel,
            base_omega: self.base_omega,
            dq: self.dq,
            pc_applied: self.pc_applied,
            base_applied: self.base_applied,
        }
    }

    /// Every number finite: the bus message's check, as the two carry the same numbers.
    fn is_finite(&self) -> bool {
        self.to_plant().is_finite()
    }
}

/// What the actuators are to apply, bridge to hardware, once per `T_m`; each value is held
/// until the next packet (zero-order hold). World frame, SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CommandMsg {
    /// Tick of the state the joint torques were computed from (their age, for the hardware).
    pub arm_state_tick: u64,
    /// Tick of the state the base wrench was computed from.
    pub base_state_tick: u64,
    /// The joints the torques are for, `1..=MAX_JOINTS` (checked by [`decode`]; the robot
    /// checks it against its own count).
    pub n_joints: u32,
    /// Joint torques (N m; N for a prismatic joint), `n_joints` of them, then zeros.
    pub tau: [f64; MAX_JOINTS],
    /// Base wrench `[f; n]` at the base centre of mass, world (N, N m), without the PC part.
    pub base_wrench: [f64; 6],
    /// Passivity-controller wrench, same frame; the hardware applies `base_wrench + pc_wrench`
    /// and reports this part back as [`StateMsg::pc_applied`].
    pub pc_wrench: [f64; 6],
}

impl CommandMsg {
    /// Encoded size: two ticks, `n_joints`, `12 + MAX_JOINTS` `f64`.
    pub const LEN: usize = 16 + 4 + (12 + MAX_JOINTS) * 8;

    /// The command the simulated plant would apply for these bus messages: `F_b` and the PC
    /// wrench of eq. (22) as [`messages::base_actuation`] picks it (`pc_every_period`: the
    /// observer's newest; otherwise the one sampled with the base command). The robot applies
    /// their sum.
    pub fn from_bus(
        arm: &messages::ArmCommand,
        base: &messages::BaseCommand,
        pc: &messages::PcCommand,
        pc_every_period: bool,
    ) -> Self {
        let a = messages::base_actuation(base, pc, pc_every_period);
        Self {
            arm_state_tick: arm.state_tick,
            base_state_tick: base.state_tick,
            n_joints: arm.joints() as u32,
            tau: arm.tau,
            base_wrench: base.f_b,
            pc_wrench: a.pc,
        }
    }

    fn is_finite(&self) -> bool {
        [&self.tau[..], &self.base_wrench, &self.pc_wrench]
            .iter()
            .all(|s| s.iter().all(|x| x.is_finite()))
    }
}

/// Why the bridge stopped the robot ([`StopMsg::reason`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The run reached its last period.
    Finished,
    /// The divergence guard tripped.
    Guard,
    /// The run was interrupted (SIGINT or SIGTERM to the bridge: Ctrl-C, or the launcher
    /// stopping the run).
    Interrupted,
    /// A controller died (the launcher said so) and the run was stopped.
    ControllerDied,
    /// The bridge failed (the robot silent too long, a start state off the scenario's, the
    /// delay compensation out of its range, an I/O error).
    Failed,
}

impl StopReason {
    /// The code on the wire.
    pub fn code(self) -> u32 {
        match self {
            StopReason::Finished => 1,
            StopReason::Guard => 2,
            StopReason::Interrupted => 3,
            StopReason::ControllerDied => 4,
            StopReason::Failed => 5,
        }
    }

    /// The reason of a code on the wire (`None` for an unknown one: still a stop).
    pub fn from_code(c: u32) -> Option<Self> {
        [
            StopReason::Finished,
            StopReason::Guard,
            StopReason::Interrupted,
            StopReason::ControllerDied,
            StopReason::Failed,
        ]
        .into_iter()
        .find(|r| r.code() == c)
    }
}

/// Stop, bridge to hardware: go to the safe state now and stay there, whatever commands come
/// later, until reset. Sent at every end of a run the bridge lives through.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StopMsg {
    /// [`StopReason::code`]; informative only: every stop is obeyed the same way.
    pub reason: u32,
    /// Tick of the newest state the bridge received (0 if none).
    pub last_tick: u64,
}

impl StopMsg {
    /// Encoded size: `reason`, `last_tick`.
    pub const LEN: usize = 4 + 8;
}

/// The header of every packet (see the module table).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Header {
    pub magic: u32,
    pub version: u16,
    pub seq: u64,
    pub send_ns: u64,
    pub echo_send_ns: u64,
    pub echo_recv_ns: u64,
}

impl Header {
    /// Whole periods of `period_ns` from the sender's receipt of the echoed packet to this
    /// packet's `send_ns`, rounded (both on the sender's clock): for a state, how many periods
    /// the echoed command had already acted before the step that produced it (0: it acted for
    /// the first time). The bridge's predictor needs it when commands do not arrive every
    /// period.
    pub fn echo_age_periods(&self, period_ns: u64) -> u64 {
        let d = i128::from(self.send_ns) - i128::from(self.echo_recv_ns);
        if d <= 0 || period_ns == 0 || self.echo_recv_ns == 0 {
            return 0;
        }
        let p = i128::from(period_ns);
        u64::try_from((d + p / 2) / p).unwrap_or(u64::MAX)
    }
}

/// The payloads; the variant index is the kind field.
// A state is twice a command's size since the 16 joint slots of version 4; boxing it would
// allocate for every packet on the 1 kHz path, so the packet stays a plain stack value.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Payload {
    State(StateMsg),
    Command(CommandMsg),
    Stop(StopMsg),
}

impl Payload {
    pub fn kind(&self) -> Kind {
        match self {
            Payload::State(_) => Kind::State,
            Payload::Command(_) => Kind::Command,
            Payload::Stop(_) => Kind::Stop,
        }
    }
}

/// Which payload a packet carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    State,
    Command,
    Stop,
}

impl Kind {
    /// Whether a receiver that expects `self` takes a packet of kind `got`: the hardware
    /// (expecting commands) takes commands and stops, the bridge takes states.
    pub fn takes(self, got: Kind) -> bool {
        match self {
            Kind::State => got == Kind::State,
            Kind::Command | Kind::Stop => got != Kind::State,
        }
    }
}

/// One decoded packet.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Packet {
    pub header: Header,
    pub payload: Payload,
}

/// Why a datagram was rejected. The decoder's kinds come first; the link adds the ones that
/// need history (sequence) or context (source, expected kind).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WireError {
    #[error("short packet ({len} bytes)")]
    Short { len: usize },
    #[error("oversized packet ({len} bytes)")]
    Oversized { len: usize },
    #[error("bad magic {got:#010x}")]
    BadMagic { got: u32 },
    #[error("protocol version {got}, expected {VERSION}")]
    BadVersion { got: u16 },
    #[error("checksum mismatch")]
    BadChecksum,
    #[error("garbled packet (checksum valid, content not decodable)")]
    Garbled,
    #[error("non-finite number in the payload")]
    NonFinite,
    #[error("joint count {got} outside 1..={MAX_JOINTS}")]
    BadJointCount { got: u32 },
    #[error("unexpected payload kind {got:?}")]
    WrongKind { got: Kind },
    #[error("packet from an unexpected address")]
    WrongSource,
    #[error("duplicate packet (seq {seq})")]
    Duplicate { seq: u64 },
    #[error("out-of-order packet (seq {seq}, newest {newest})")]
    OutOfOrder { seq: u64, newest: u64 },
    #[error("replayed or stale packet (seq {seq}, newest {newest})")]
    Replayed { seq: u64, newest: u64 },
    #[error("encode buffer too small")]
    Encode,
}

fn config() -> impl bincode::config::Config {
    bincode::config::standard()
        .with_little_endian()
        .with_fixed_int_encoding()
        .with_limit::<MAX_LEN>()
}

/// Encodes `packet` into `buf`, returns the datagram's length. No allocation.
pub fn encode(packet: &Packet, buf: &mut [u8; MAX_LEN]) -> Result<usize, WireError> {
    let n = bincode::serde::encode_into_slice(packet, &mut buf[..MAX_LEN - CRC_LEN], config())
        .map_err(|_| WireError::Encode)?;
    let crc = crc32fast::hash(&buf[..n]);
    buf[n..n + CRC_LEN].copy_from_slice(&crc.to_le_bytes());
    Ok(n + CRC_LEN)
}

/// Decodes one datagram, checking in order: length, magic, version, checksum, content, and that
/// every number is finite. No allocation, no panic, whatever the bytes.
pub fn decode(bytes: &[u8]) -> Result<Packet, WireError> {
    let len = bytes.len();
    if len < MIN_LEN {
        return Err(WireError::Short { len });
    }
    if len > MAX_LEN {
        return Err(WireError::Oversized { len });
    }
    let magic = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
    if magic != MAGIC {
        return Err(WireError::BadMagic { got: magic });
    }
    let version = u16::from_le_bytes([bytes[4], bytes[5]]);
    if version != VERSION {
        return Err(WireError::BadVersion { got: version });
    }
    let (body, tail) = bytes.split_at(len - CRC_LEN);
    let crc = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    if crc32fast::hash(body) != crc {
        return Err(WireError::BadChecksum);
    }
    let (packet, used): (Packet, usize) = bincode::serde::decode_from_slice(body, config())
        .map_err(|e| match e {
            bincode::error::DecodeError::UnexpectedEnd { .. } => WireError::Short { len },
            _ => WireError::Garbled,
        })?;
    if used != body.len() {
        return Err(WireError::Oversized { len });
    }
    let finite = match &packet.payload {
        Payload::State(s) => s.is_finite(),
        Payload::Command(c) => c.is_finite(),
        Payload::Stop(_) => true,
    };
    if !finite {
        return Err(WireError::NonFinite);
    }
    let joints = match &packet.payload {
        Payload::State(s) => Some(s.n_joints),
        Payload::Command(c) => Some(c.n_joints),
        Payload::Stop(_) => None,
    };
    if let Some(n) = joints
        && !(1..=MAX_JOINTS as u32).contains(&n)
    {
        return Err(WireError::BadJointCount { got: n });
    }
    Ok(packet)
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn state_packet(seq: u64) -> Packet {
        Packet {
            header: Header {
                magic: MAGIC,
                version: VERSION,
                seq,
                send_ns: 1_000 + seq,
                echo_send_ns: 7,
                echo_recv_ns: 9,
            },
            payload: Payload::State(StateMsg {
                tick: seq,
                t_s: seq as f64 * 1e-3,
                n_joints: 7,
                base_quat: [1.0, 0.0, 0.0, 0.0],
                q: messages::joint_array(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]),
                ..StateMsg::default()
            }),
        }
    }

    fn command_packet() -> Packet {
        Packet {
            header: Header {
                magic: MAGIC,
                version: VERSION,
                seq: 3,
                ..Header::default()
            },
            payload: Payload::Command(CommandMsg {
                n_joints: 7,
                tau: messages::joint_array(&[1.0, -2.0, 3.0, 0.0, 0.5, 0.25, -1e-9]),
                base_wrench: [10.0; 6],
                ..CommandMsg::default()
            }),
        }
    }

    fn encoded(p: &Packet) -> Vec<u8> {
        let mut buf = [0u8; MAX_LEN];
        let n = encode(p, &mut buf).unwrap();
        buf[..n].to_vec()
    }

    /// Re-seals a tampered body with a valid checksum (a sender bug, not line noise).
    fn reseal(mut body: Vec<u8>) -> Vec<u8> {
        let crc = crc32fast::hash(&body);
        body.extend_from_slice(&crc.to_le_bytes());
        body
    }

    #[test]
    fn echo_age_counts_whole_periods_on_the_senders_clock() {
        let h = |send_ns, echo_recv_ns| Header {
            send_ns,
            echo_recv_ns,
            ..Header::default()
        };
        // Received just after the deadline the state is stamped with: acted for the first time.
        assert_eq!(h(5_000_000, 5_000_040).echo_age_periods(1_000_000), 0);
        assert_eq!(h(8_000_000, 5_000_040).echo_age_periods(1_000_000), 3);
        assert_eq!(h(8_600_000, 5_000_000).echo_age_periods(1_000_000), 4);
        // Nothing received yet, or no period: 0.
        assert_eq!(h(8_000_000, 0).echo_age_periods(1_000_000), 0);
        assert_eq!(h(8_000_000, 1).echo_age_periods(0), 0);
    }

    #[test]
    fn round_trip_at_the_documented_lengths_and_offsets() {
        let stop = Packet {
            payload: Payload::Stop(StopMsg {
                reason: StopReason::Guard.code(),
                last_tick: 77,
            }),
            ..command_packet()
        };
        for p in [state_packet(42), command_packet(), stop] {
            let b = encoded(&p);
            let (expected, kind) = match p.payload {
                Payload::State(_) => (STATE_LEN, 0),
                Payload::Command(_) => (COMMAND_LEN, 1),
                Payload::Stop(_) => (STOP_LEN, 2),
            };
            assert_eq!(b.len(), expected);
            assert_eq!(&b[..4], b"SBRG");
            assert_eq!(u16::from_le_bytes([b[4], b[5]]), VERSION);
            assert_eq!(
                u64::from_le_bytes(b[6..14].try_into().unwrap()),
                p.header.seq
            );
            assert_eq!(u32::from_le_bytes(b[38..42].try_into().unwrap()), kind);
            assert_eq!(decode(&b).unwrap(), p);
        }
        assert_eq!(STATE_LEN, 526);
        assert_eq!(COMMAND_LEN, 290);
        assert_eq!(STOP_LEN, 58);
        for r in [1, 2, 3, 4, 5] {
            assert_eq!(StopReason::from_code(r).map(StopReason::code), Some(r));
        }
        assert_eq!(StopReason::from_code(0), None);
    }

    #[test]
    fn short_packets_are_rejected() {
        let b = encoded(&state_packet(1));
        for n in [0, 1, 5, MIN_LEN - 1] {
            assert_eq!(decode(&b[..n]), Err(WireError::Short { len: n }));
        }
        // Truncated but re-sealed: the payload ends early.
        let t = reseal(b[..STATE_LEN - 4 - 10].to_vec());
        assert_eq!(decode(&t), Err(WireError::Short { len: t.len() }));
        // Truncated as line noise would: the checksum catches it.
        assert_eq!(decode(&b[..STATE_LEN - 10]), Err(WireError::BadChecksum));
    }

    #[test]
    fn oversized_packets_are_rejected() {
        let mut b = encoded(&state_packet(1));
        b.resize(MAX_LEN + 1, 0);
        assert_eq!(decode(&b), Err(WireError::Oversized { len: MAX_LEN + 1 }));
        // A command packet with trailing bytes, re-sealed: longer than its kind.
        let mut c = encoded(&command_packet());
        c.truncate(COMMAND_LEN - 4);
        c.extend_from_slice(&[0; 8]);
        let c = reseal(c);
        assert_eq!(decode(&c), Err(WireError::Oversized { len: c.len() }));
    }

    #[test]
    fn bad_magic_and_version_are_rejected() {
        let mut b = encoded(&state_packet(1));
        b[0] = b'X';
        assert!(matches!(decode(&b), Err(WireError::BadMagic { .. })));
        let mut b = encoded(&state_packet(1));
        b[4..6].copy_from_slice(&1u16.to_le_bytes());
        assert_eq!(decode(&b), Err(WireError::BadVersion { got: 1 }));
    }

    #[test]
    fn any_flipped_bit_fails_the_checksum_or_an_earlier_check() {
        let b = encoded(&state_packet(5));
        for byte in 0..b.len() {
            for bit in 0..8 {
                let mut g = b.clone();
                g[byte] ^= 1 << bit;
                assert!(decode(&g).is_err(), "byte {byte} bit {bit}");
            }
        }
    }

    #[test]
    fn garbled_content_with_a_valid_checksum_is_rejected() {
        let b = encoded(&state_packet(5));
        let mut body = b[..b.len() - 4].to_vec();
        body[38..42].copy_from_slice(&7u32.to_le_bytes()); // no such payload kind
        assert_eq!(decode(&reseal(body)), Err(WireError::Garbled));
        let mut body = b[..b.len() - 4].to_vec();
        body[HEADER_LEN + 24..HEADER_LEN + 32].copy_from_slice(&f64::NAN.to_le_bytes());
        assert_eq!(decode(&reseal(body)), Err(WireError::NonFinite));
    }

    #[test]
    fn a_joint_count_outside_the_capacity_is_rejected() {
        // State: `n_joints` after `tick`, `t_s`, `status`; command: after the two ticks.
        for (packet, at) in [
            (state_packet(5), HEADER_LEN + 20),
            (command_packet(), HEADER_LEN + 16),
        ] {
            for (n, ok) in [
                (0u32, false),
                (1, true),
                (16, true),
                (17, false),
                (u32::MAX, false),
            ] {
                let b = encoded(&packet);
                let mut body = b[..b.len() - 4].to_vec();
                body[at..at + 4].copy_from_slice(&n.to_le_bytes());
                let got = decode(&reseal(body));
                if ok {
                    assert!(got.is_ok(), "{n}: {got:?}");
                } else {
                    assert_eq!(got, Err(WireError::BadJointCount { got: n }));
                }
            }
        }
    }
}
