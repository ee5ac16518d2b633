//! Sample quantiles: linear interpolation between order statistics (Hyndman and Fan's type 7,
//! the default of R and NumPy), over the finite values only.

/// The `q`-quantile (`0 <= q <= 1`) of `xs`; `None` when no value is finite.
pub fn quantile(xs: &[f64], q: f64) -> Option<f64> {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() || !(0.0..=1.0).contains(&q) {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    Some(v[lo] + (h - lo as f64) * (v[hi] - v[lo]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_7_values() {
        let xs = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0];
        assert_eq!(quantile(&xs, 0.0), Some(1.0));
        assert_eq!(quantile(&xs, 1.0), Some(9.0));
        // numpy.quantile([3,1,4,1,5,9,2,6], 0.5) = 3.5; 0.9 -> 6.9.
        assert_eq!(quantile(&xs, 0.5), Some(3.5));
        assert!((quantile(&xs, 0.9).unwrap() - 6.9).abs() < 1e-12);
        assert_eq!(quantile(&[f64::NAN], 0.5), None);
    }
}
