//! Protobuf wire format, written by hand into a reused buffer: the recording's own messages are
//! flat (integers, doubles, fixed-length arrays of doubles), so a dozen lines replace generated
//! code and allocate nothing per message.
//!
//! Fields are numbered by the order they are written: [`Pb`] numbers them 1, 2, 3... so that
//! a message's writer and its schema's field list (`recording_channels`) cannot disagree on a
//! number, only on the order, which the tests check by decoding every message.
//!
//! Every double is rounded to the recording's mantissa bits here (`[record]
//! mcap_mantissa_bits`, `mantissa_rounding`), so that no channel can forget it.

use crate::mantissa_rounding::round_mantissa;

/// Writes one message's fields, numbered in call order from 1.
pub struct Pb<'a> {
    out: &'a mut Vec<u8>,
    next: u32,
    /// Mantissa bits each double keeps (52: all).
    bits: u32,
}

/// Wire types (protobuf encoding spec).
const VARINT: u8 = 0;
const I64: u8 = 1;
const LEN: u8 = 2;

impl<'a> Pb<'a> {
    /// Clears `out` and starts a message in it, its doubles rounded to `bits` mantissa bits.
    pub fn start(out: &'a mut Vec<u8>, bits: u32) -> Self {
        out.clear();
        Self { out, next: 1, bits }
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
        self.out
            .extend_from_slice(&round_mantissa(v, self.bits).to_le_bytes());
    }

    /// `repeated double`, packed.
    pub fn arr(&mut self, v: &[f64]) {
        self.tag(LEN);
        varint(self.out, 8 * v.len() as u64);
        for &x in v {
            self.out
                .extend_from_slice(&round_mantissa(x, self.bits).to_le_bytes());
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
        let mut p = Pb::start(&mut buf, 52);
        p.uint(300);
        p.int(-1);
        p.num(1.5);
        p.skip();
        p.arr(&[1.0, f64::NAN, -0.0]);
        assert_eq!(p.fields(), 5);
        assert_eq!(buf, want);
    }

    #[test]
    fn every_double_is_rounded_and_nothing_else() {
        let x = 1.0 + (-40f64).exp2() + (-3f64).exp2();
        let mut want = Vec::new();
        prost::encoding::uint64::encode(1, &(u64::MAX - 1), &mut want);
        prost::encoding::double::encode(2, &round_mantissa(x, 28), &mut want);
        prost::encoding::double::encode_packed(3, &[1.125, round_mantissa(-x, 28)], &mut want);
        let mut buf = Vec::new();
        let mut p = Pb::start(&mut buf, 28);
        p.uint(u64::MAX - 1);
        p.num(x);
        p.arr(&[1.125, -x]);
        assert_eq!(buf, want);
        assert_eq!(round_mantissa(x, 28), 1.125);
    }
}
