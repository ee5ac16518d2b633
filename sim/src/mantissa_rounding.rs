//! Rounding a double to fewer mantissa bits, for the MCAP recording (`[record]
//! mcap_mantissa_bits`): the value stays an f64 (the schemas say `double`), only its lowest
//! mantissa bits become zero, which zstd then stores in next to nothing. A smooth trajectory
//! sampled at 1 kHz changes from one period to the next in its low mantissa bytes, which are
//! round-off noise at that scale and more than half of the compressed file (README, "The MCAP
//! file's size").
//!
//! IEEE 754 binary64: sign (1 bit), exponent (11), mantissa (52, the leading one implicit). A
//! value rounded to `bits` mantissa bits is the nearest one with zeros below them, ties to
//! even (IEEE's default rounding). A carry out of the mantissa moves the exponent up by one,
//! which is the right answer (1.111...1 rounds to 10.0).

/// The bits of an f64's mantissa (the trailing significand field).
const MANTISSA_BITS: u32 = 52;

/// `x` with its mantissa rounded to nearest (ties to even) at `bits` explicit bits.
///
/// For a normal `x`, `|round_mantissa(x, bits) - x| <= max_relative_error(bits) * |x|`, and the
/// sign is kept. Zero, infinities and NaN are returned as they are, and `bits >= 52` returns
/// `x` unchanged. Subnormals (below 2.2e-308) have fewer bits to begin with: they are rounded
/// at the same bit position, so their error is absolute (at most 2^-1075 * 2^(52 - bits)),
/// not relative. A finite value that would round up past the largest finite double is cut
/// (rounded toward zero) instead, so that no infinity appears that was not there.
pub fn round_mantissa(x: f64, bits: u32) -> f64 {
    if bits >= MANTISSA_BITS || !x.is_finite() {
        return x;
    }
    let drop = MANTISSA_BITS - bits;
    let u = x.to_bits();
    let low = (1u64 << drop) - 1;
    let half = 1u64 << (drop - 1);
    // Ties to even: a tie rounds up only when the last kept bit is one.
    let kept_lsb = (u >> drop) & 1;
    let up = (u & low) > half || ((u & low) == half && kept_lsb == 1);
    let cut = u & !low;
    // Adding one unit of the kept bits carries into the exponent when the mantissa is all
    // ones; the sign bit is never reached, as the exponent of a finite value is below 0x7ff.
    let r = if up { cut + (1u64 << drop) } else { cut };
    let rounded = f64::from_bits(r);
    if rounded.is_finite() {
        rounded
    } else {
        f64::from_bits(cut)
    }
}

/// The bound on `|round_mantissa(x, bits) - x| / |x|` for a normal `x`: half a unit of the
/// last kept bit, 2^-(bits + 1) (0 for 52 bits: nothing is rounded).
pub fn max_relative_error(bits: u32) -> f64 {
    if bits >= MANTISSA_BITS {
        0.0
    } else {
        (-f64::from(bits + 1)).exp2()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn values_with_few_bits_are_kept_and_halves_go_to_even() {
        assert_eq!(round_mantissa(1.5, 1), 1.5);
        assert_eq!(round_mantissa(-0.75, 1), -0.75);
        // 1.25 is 1.01b: with one bit it lies halfway between 1.0 and 1.5; even is 1.0.
        assert_eq!(round_mantissa(1.25, 1), 1.0);
        // 1.75 is 1.11b: halfway between 1.5 and 2.0; even is 2.0 (the carry moves the exponent).
        assert_eq!(round_mantissa(1.75, 1), 2.0);
        assert_eq!(round_mantissa(-1.75, 1), -2.0);
        // Just above a half rounds up, just below rounds down.
        assert_eq!(round_mantissa(1.25 + f64::EPSILON, 1), 1.5);
        assert_eq!(round_mantissa(1.25 - f64::EPSILON, 1), 1.0);
        // 1 + 2^-30 has bit 30 set: below the 28 kept bits, less than a half of the last one.
        assert_eq!(round_mantissa(1.0 + (-30f64).exp2(), 28), 1.0);
        assert_eq!(
            round_mantissa(1.0 + (-28f64).exp2(), 28),
            1.0 + (-28f64).exp2()
        );
    }

    #[test]
    fn specials_pass_through_and_nothing_overflows() {
        for x in [0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(round_mantissa(x, 10).to_bits(), x.to_bits());
        }
        assert!(round_mantissa(f64::NAN, 10).is_nan());
        // The largest double would round up to infinity: it is cut instead.
        let r = round_mantissa(f64::MAX, 10);
        assert!(r.is_finite() && r <= f64::MAX && r > 0.99 * f64::MAX);
        assert_eq!(round_mantissa(-f64::MAX, 10), -r);
        // Subnormals: rounded at the same bit position, never to a different sign.
        let tiny = f64::from_bits(0x0000_0000_00ff_ffff);
        assert!(round_mantissa(tiny, 28) >= 0.0);
        assert_eq!(round_mantissa(tiny, 52), tiny);
        assert_eq!(max_relative_error(52), 0.0);
        assert_eq!(max_relative_error(28), 1.862645149230957e-9);
    }

    proptest! {
        #[test]
        fn the_error_is_within_half_a_unit_of_the_last_kept_bit(
            u in any::<u64>(),
            bits in 1u32..=52,
        ) {
            let x = f64::from_bits(u);
            prop_assume!(x.is_normal() && x.abs() < f64::MAX / 2.0);
            let r = round_mantissa(x, bits);
            prop_assert!((r - x).abs() <= max_relative_error(bits) * x.abs(), "{x} {bits} {r}");
            prop_assert_eq!(r.is_sign_negative(), x.is_sign_negative());
            // The low bits are zero, so rounding again changes nothing.
            prop_assert_eq!(round_mantissa(r, bits).to_bits(), r.to_bits());
            // Nearest: no double with `bits` bits between is closer (the neighbours of r).
            let step = if bits == 52 { 1 } else { 1u64 << (52 - bits) };
            for n in [r.to_bits().wrapping_sub(step), r.to_bits().wrapping_add(step)] {
                let other = f64::from_bits(n);
                if other.is_finite() && other.is_sign_negative() == x.is_sign_negative() {
                    prop_assert!((other - x).abs() >= (r - x).abs(), "{x} {bits}: {other} nearer than {r}");
                }
            }
        }

        #[test]
        fn rounding_keeps_the_order(a in any::<f64>(), b in any::<f64>(), bits in 1u32..=52) {
            prop_assume!(a.is_finite() && b.is_finite() && a <= b);
            prop_assert!(round_mantissa(a, bits) <= round_mantissa(b, bits));
        }
    }
}
