//! The Wilson score interval of a share (Wilson 1927): `k` successes of `n` trials, at the
//! normal quantile `z` (1.959964 for 95 %). Unlike `p +- z sqrt(p(1-p)/n)` it stays in [0, 1]
//! and does not shrink to a point at `k = 0` or `k = n`, where qualification campaigns live.

/// z of a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// `(low, high)` of the share `k / n`; `None` for `n = 0`.
pub fn wilson(k: u64, n: u64, z: f64) -> Option<(f64, f64)> {
    if n == 0 || k > n {
        return None;
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Some(((centre - half).max(0.0), (centre + half).min(1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        // 95 % Wilson for 8 of 10: (0.4902, 0.9433) (Newcombe 1998, table I style values).
        let (lo, hi) = wilson(8, 10, Z95).unwrap();
        assert!(
            (lo - 0.4902).abs() < 1e-4 && (hi - 0.9433).abs() < 1e-4,
            "{lo} {hi}"
        );
        // All of 200: the lower bound is n / (n + z^2).
        let (lo, hi) = wilson(200, 200, Z95).unwrap();
        assert!((lo - 200.0 / (200.0 + Z95 * Z95)).abs() < 1e-12 && hi == 1.0);
        let (lo, _) = wilson(0, 50, Z95).unwrap();
        assert_eq!(lo, 0.0);
        assert!(wilson(0, 0, Z95).is_none());
    }
}
