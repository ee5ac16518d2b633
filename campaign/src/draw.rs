//! A counter-based random stream: the `n`-th number of stream `(seed, run, dispersion,
//! attempt)` is a fixed function of those five integers, so that run `i` is drawn alike
//! whatever ran before it, on whatever host, in whatever order or shard.
//!
//! The function is SplitMix64's output mix (Steele, Lea and Flood 2014) over a key made by
//! mixing the stream's coordinates in turn: `x_n = mix(key + n * golden)`.

/// 2^64 / the golden ratio, SplitMix64's increment.
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64's finaliser: a bijection of `u64` with good avalanche.
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The numbers of one stream, in order.
#[derive(Clone, Debug)]
pub struct Stream {
    key: u64,
    n: u64,
}

impl Stream {
    /// Stream `(seed, run, dispersion, attempt)`: `attempt` counts redraws of a run whose
    /// draw was refused (a nonphysical inertia).
    pub fn new(seed: u64, run: u64, dispersion: u64, attempt: u64) -> Self {
        let mut key = mix(seed ^ GOLDEN);
        for c in [run, dispersion, attempt] {
            key = mix(key ^ mix(c.wrapping_add(GOLDEN)));
        }
        Self { key, n: 0 }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.n += 1;
        mix(self.key.wrapping_add(self.n.wrapping_mul(GOLDEN)))
    }

    /// U[0, 1), 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// N(0, 1) (Box-Muller, one of the pair).
    pub fn normal(&mut self) -> f64 {
        let u = 1.0 - self.unit();
        let v = self.unit();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stream_depends_on_its_coordinates_only() {
        let a: Vec<u64> = (0..4).map(|_| Stream::new(7, 3, 1, 0).next_u64()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let mut s = Stream::new(7, 3, 1, 0);
        let first = s.next_u64();
        assert_ne!(first, s.next_u64());
        for other in [
            Stream::new(8, 3, 1, 0),
            Stream::new(7, 4, 1, 0),
            Stream::new(7, 3, 2, 0),
            Stream::new(7, 3, 1, 1),
        ] {
            assert_ne!(other.clone().next_u64(), first);
        }
    }

    #[test]
    fn unit_is_in_range_and_roughly_uniform() {
        let mut s = Stream::new(1, 0, 0, 0);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| s.unit()).collect();
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        let mean = xs.iter().sum::<f64>() / n as f64;
        // Standard error of the mean of U(0,1) over 20000: 0.002; 5 sigma.
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
        let below = xs.iter().filter(|&&x| x < 0.25).count() as f64 / n as f64;
        assert!((below - 0.25).abs() < 0.016, "{below}");
    }
}
