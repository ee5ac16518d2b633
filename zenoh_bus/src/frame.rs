//! The wire form of one message on the link: a fixed header, then the message's `#[repr(C)]`
//! bytes as they are in memory (both ends are the same build for the same target: the
//! header's version and size checks refuse anything else).
//!
//! Header (32 bytes, little endian): magic `SATZ`, format version (u16), kind (u16: message,
//! wake, bye, ready, report), type id (u32: FNV-1a of the topic name; for a wake the target node), payload
//! size (u32), the sender's frame count (u64, from 0: a gap is a lost frame), the sender's
//! monotonic clock when sent (u64, ns).

use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use schedule::NodeId;
use transport::Topic;

pub const MAGIC: [u8; 4] = *b"SATZ";
/// Bump when the header or any message's layout changes.
pub const VERSION: u16 = 1;
pub const HEADER_LEN: usize = 32;

/// What a frame carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A topic's message; `id` is the topic's [`type_id`].
    Message = 1,
    /// A wake-up event; `id` is the target node, the payload the event id (u32).
    Wake = 2,
    /// The sender ends the run (a clean stop, not a lost link).
    Bye = 3,
    /// The sender's ports are open: what it is sent from now on is read.
    Ready = 4,
    /// The sender's closing report (JSON text, at most [`MAX_REPORT`] bytes), after a bye.
    Report = 5,
}

/// The longest closing report a frame may carry.
pub const MAX_REPORT: usize = 64 * 1024;

/// Why a received frame was dropped without being decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reject {
    /// Shorter than a header, or not our magic: foreign or garbage.
    Garbage,
    /// Our magic, another format version.
    Version,
    /// A kind or topic this build does not know.
    Unknown,
    /// The size field, the payload's length and the topic's size disagree.
    Size,
}

/// A checked frame, borrowing the payload.
#[derive(Debug, PartialEq, Eq)]
pub struct Frame<'a> {
    pub kind: Kind,
    pub id: u32,
    pub seq: u64,
    pub sent_ns: u64,
    pub payload: &'a [u8],
}

/// FNV-1a of a topic name: the topic's id on the wire.
pub const fn type_id(name: &str) -> u32 {
    let b = name.as_bytes();
    let mut h: u32 = 0x811c_9dc5;
    let mut i = 0;
    while i < b.len() {
        h ^= b[i] as u32;
        h = h.wrapping_mul(0x0100_0193);
        i += 1;
    }
    h
}

/// The topics that may cross the link, with their sizes: the four control messages, which
/// are plain numbers without padding (the `messages` layout test), so any byte pattern of the
/// right size is a valid value and no padding byte is ever read. `Supervision` (padded, the
/// launcher's word to its local plant) never crosses.
pub const TOPICS: [(&str, usize); 4] = [
    (PlantState::NAME, size_of::<PlantState>()),
    (ArmCommand::NAME, size_of::<ArmCommand>()),
    (BaseCommand::NAME, size_of::<BaseCommand>()),
    (PcCommand::NAME, size_of::<PcCommand>()),
];

/// The size of topic `id`, if it may cross the link.
pub fn topic_size(id: u32) -> Option<usize> {
    TOPICS
        .iter()
        .find(|(name, _)| type_id(name) == id)
        .map(|&(_, size)| size)
}

/// Whether `T` may cross the link (see [`TOPICS`]).
pub fn crosses<T: Topic>() -> bool {
    TOPICS
        .iter()
        .any(|&(name, size)| name == T::NAME && size == size_of::<T>())
}

/// Appends the frame to `out` (cleared first).
pub fn encode(out: &mut Vec<u8>, kind: Kind, id: u32, (seq, sent_ns): (u64, u64), payload: &[u8]) {
    out.clear();
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(kind as u16).to_le_bytes());
    out.extend_from_slice(&id.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(&seq.to_le_bytes());
    out.extend_from_slice(&sent_ns.to_le_bytes());
    out.extend_from_slice(payload);
}

/// The bytes of message `v`; `None` for a type that does not [`cross`](crosses).
pub fn message_bytes<T: Topic>(v: &T) -> Option<&[u8]> {
    if !crosses::<T>() {
        return None;
    }
    // SAFETY: `T` is one of the padding-free `#[repr(C)]` messages (checked above), so all
    // its `size_of::<T>()` bytes are initialised.
    Some(unsafe { std::slice::from_raw_parts((v as *const T).cast::<u8>(), size_of::<T>()) })
}

/// Message `T` from a payload of exactly its size (checked by [`decode`] and here).
pub fn message_from<T: Topic>(payload: &[u8]) -> Option<T> {
    if payload.len() != size_of::<T>() || !crosses::<T>() {
        return None;
    }
    let mut v = T::default();
    // SAFETY: the sizes match; `T` is a padding-free message of plain numbers, for which every
    // byte pattern is a valid value; the regions do not overlap.
    unsafe {
        std::ptr::copy_nonoverlapping(
            payload.as_ptr(),
            (&mut v as *mut T).cast::<u8>(),
            size_of::<T>(),
        )
    };
    Some(v)
}

/// The event id of a wake frame's payload (4 bytes, checked by [`decode`]).
pub fn message_id(payload: &[u8]) -> u32 {
    if payload.len() == 4 {
        u32_at(payload, 0)
    } else {
        0
    }
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}
fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}
fn u64_at(b: &[u8], at: usize) -> u64 {
    let mut v = [0u8; 8];
    v.copy_from_slice(&b[at..at + 8]);
    u64::from_le_bytes(v)
}

/// Checks a received frame: magic, version, kind, topic and sizes; nothing is decoded unless
/// all of them hold.
pub fn decode(b: &[u8]) -> Result<Frame<'_>, Reject> {
    if b.len() < HEADER_LEN || b[..4] != MAGIC {
        return Err(Reject::Garbage);
    }
    if u16_at(b, 4) != VERSION {
        return Err(Reject::Version);
    }
    let id = u32_at(b, 8);
    let size = u32_at(b, 12) as usize;
    let payload = &b[HEADER_LEN..];
    if size != payload.len() {
        return Err(Reject::Size);
    }
    let (kind, expected) = match u16_at(b, 6) {
        1 => (Kind::Message, topic_size(id).ok_or(Reject::Unknown)?),
        2 if (id as usize) < NodeId::ALL.len() => (Kind::Wake, 4),
        3 => (Kind::Bye, 0),
        4 => (Kind::Ready, 0),
        5 if size <= MAX_REPORT => (Kind::Report, size),
        _ => return Err(Reject::Unknown),
    };
    if size != expected {
        return Err(Reject::Size);
    }
    Ok(Frame {
        kind,
        id,
        seq: u64_at(b, 16),
        sent_ns: u64_at(b, 24),
        payload,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state_frame() -> Vec<u8> {
        let s = PlantState {
            tick: 42,
            t_s: 0.042,
            ..Default::default()
        };
        let mut out = vec![];
        encode(
            &mut out,
            Kind::Message,
            type_id(PlantState::NAME),
            (3, 7),
            message_bytes(&s).unwrap(),
        );
        out
    }

    #[test]
    fn a_message_comes_back_bit_for_bit() {
        let b = state_frame();
        let f = decode(&b).unwrap();
        assert_eq!((f.kind, f.seq, f.sent_ns), (Kind::Message, 3, 7));
        let s: PlantState = message_from(f.payload).unwrap();
        assert_eq!((s.tick, s.t_s), (42, 0.042));
    }

    #[test]
    fn garbage_short_or_foreign_bytes_are_rejected() {
        assert_eq!(decode(b""), Err(Reject::Garbage));
        assert_eq!(decode(b"hello, robot"), Err(Reject::Garbage));
        let mut b = state_frame();
        b[0] = b'X';
        assert_eq!(decode(&b), Err(Reject::Garbage));
        assert_eq!(decode(&[0xff; 600]), Err(Reject::Garbage));
    }

    #[test]
    fn another_format_version_is_rejected() {
        let mut b = state_frame();
        b[4..6].copy_from_slice(&(VERSION + 1).to_le_bytes());
        assert_eq!(decode(&b), Err(Reject::Version));
    }

    #[test]
    fn a_wrong_size_is_rejected_whichever_field_lies() {
        // Payload cut short, the size field still the message's.
        let b = state_frame();
        assert_eq!(decode(&b[..b.len() - 8]), Err(Reject::Size));
        // Size field and payload agree, but not with the topic (an ArmCommand's bytes as a
        // PlantState).
        let a = ArmCommand::default();
        let mut out = vec![];
        encode(
            &mut out,
            Kind::Message,
            type_id(PlantState::NAME),
            (0, 0),
            message_bytes(&a).unwrap(),
        );
        assert_eq!(decode(&out), Err(Reject::Size));
        // A wake with a payload of the wrong length.
        encode(&mut out, Kind::Wake, NodeId::Base as u32, (0, 0), &[1, 2]);
        assert_eq!(decode(&out), Err(Reject::Size));
    }

    #[test]
    fn unknown_topics_kinds_and_nodes_are_rejected() {
        let mut out = vec![];
        encode(
            &mut out,
            Kind::Message,
            type_id("launcher/supervision"),
            (0, 0),
            &[0; 16],
        );
        assert_eq!(decode(&out), Err(Reject::Unknown));
        encode(&mut out, Kind::Wake, 99, (0, 0), &0u32.to_le_bytes());
        assert_eq!(decode(&out), Err(Reject::Unknown));
        let mut b = state_frame();
        b[6..8].copy_from_slice(&9u16.to_le_bytes());
        assert_eq!(decode(&b), Err(Reject::Unknown));
    }

    #[test]
    fn topic_ids_are_distinct_and_only_padding_free_messages_cross() {
        let ids: Vec<u32> = TOPICS.iter().map(|(n, _)| type_id(n)).collect();
        for (i, a) in ids.iter().enumerate() {
            assert!(!ids[i + 1..].contains(a));
        }
        assert!(crosses::<BaseCommand>());
        assert!(!crosses::<messages::Supervision>());
        assert!(message_from::<PlantState>(&[0; 3]).is_none());
    }
}
