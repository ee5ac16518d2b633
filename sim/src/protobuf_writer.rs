//! Protobuf wire format, written by hand into a reused buffer: the recording's own messages are
//! flat (integers, doubles, fixed-length arrays of doubles), so a dozen lines replace generated
//! code and allocate nothing per message.
//!
//! Fields are numbered by the order they are written: [`Pb`] numbers them 1, 2, 3... so that
//! a message's writer and its schema's field list (`recording_channels`) cannot disagree on a
//! number, only on the order, which the tests check by decoding every message.

/// Writes one message's fields, numbered in call order from 1.
pub struct Pb<'a> {
    out: &'a mut Vec<u8>,
    next: u32,
}

/// Wire types (protobuf encoding spec).
const VARINT: u8 = 0;
const I64: u8 = 1;
const LEN: u8 = 2;

impl<'a> Pb<'a> {
    /// Clears `out` and starts a message in it.
    pub fn start(out: &'a mut Vec<u8>) -> Self {
        out.clear();
        Self { out, next: 1 }
    }

    /// Fields written (or skipped) so far.
    #[cfg(test)]
    pub fn fields(&self) -> u32 {
        self.next - 1
    }

    fn tag(&mut self, wire: u8) {
        let key = (u64::from(self.next) << 3) | u64::from(wire);
        self.next += 1;
        varint(self.out, key);
    }

    /// `uint64`.
    pub fn uint(&mut self, v: u64) {
        self.tag(VARINT);
        varint(self.out, v);
    }

    /// `int64` (two's complement, ten bytes when negative, as the spec says).
    pub fn int(&mut self, v: i64) {
        self.tag(VARINT);
        varint(self.out, v as u64);
    }

    /// `double`; NaN and infinities pass through (protobuf has them, JSON had not).
    pub fn num(&mut self, v: f64) {
        self.tag(I64);
        self.out.extend_from_slice(&v.to_le_bytes());
    }

    /// `repeated double`, packed.
    pub fn arr(&mut self, v: &[f64]) {
        self.tag(LEN);
        varint(self.out, 8 * v.len() as u64);
        for x in v {
            self.out.extend_from_slice(&x.to_le_bytes());
        }
    }

    /// Leaves a field out (an empty repeated field: "not measured").
    pub fn skip(&mut self) {
        self.next += 1;
    }
}

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bytes_are_protobuf_as_prost_writes_them() {
        // The same message through prost's own encoders.
        let mut want = Vec::new();
        prost::encoding::uint64::encode(1, &300, &mut want);
        prost::encoding::int64::encode(2, &-1, &mut want);
        prost::encoding::double::encode(3, &1.5, &mut want);
        prost::encoding::double::encode_packed(5, &[1.0, f64::NAN, -0.0], &mut want);
        let mut buf = Vec::new();
        let mut p = Pb::start(&mut buf);
        p.uint(300);
        p.int(-1);
        p.num(1.5);
        p.skip();
        p.arr(&[1.0, f64::NAN, -0.0]);
        assert_eq!(p.fields(), 5);
        assert_eq!(buf, want);
    }
}
