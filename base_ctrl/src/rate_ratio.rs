//! Multi-rate ratio `n = T_b / T_m` (Sec. II-C).

use crate::error::BaseError;

/// `n = T_b / T_m` as an integer ≥ 1.
///
/// Errors: `t_m` or `t_b` not positive and finite ([`BaseError::InvalidPeriod`] naming it);
/// `T_b` not within `1e-9 · T_b` of `n T_m` for an integer `n ≥ 1` that fits in `u32`
/// ([`BaseError::NotIntegerMultiple`]). Example: `rate_ratio(0.001, 0.5) == Ok(500)`.
pub fn rate_ratio(t_m: f64, t_b: f64) -> Result<u32, BaseError> {
    for (field, value) in [("t_m", t_m), ("t_b", t_b)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(BaseError::InvalidPeriod { field, value });
        }
    }
    let ratio = t_b / t_m;
    let n = ratio.round();
    let ok = n >= 1.0 && n <= f64::from(u32::MAX) && (t_b - n * t_m).abs() <= 1e-9 * t_b;
    if !ok {
        return Err(BaseError::NotIntegerMultiple { t_m, t_b });
    }
    // In range [1, u32::MAX] and integral, so the cast is exact.
    Ok(n as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_rates() {
        assert_eq!(rate_ratio(0.001, 0.5).unwrap(), 500);
        assert_eq!(rate_ratio(0.001, 0.001).unwrap(), 1);
        assert_eq!(rate_ratio(0.001, 0.003).unwrap(), 3); // 0.003/0.001 is not exactly 3.0
    }

    #[test]
    fn rejects_bad_periods() {
        assert!(matches!(
            rate_ratio(0.0, 0.5),
            Err(BaseError::InvalidPeriod { field: "t_m", .. })
        ));
        assert!(matches!(
            rate_ratio(0.001, -0.5),
            Err(BaseError::InvalidPeriod { field: "t_b", .. })
        ));
        assert!(matches!(
            rate_ratio(f64::NAN, 0.5),
            Err(BaseError::InvalidPeriod { field: "t_m", .. })
        ));
        assert!(matches!(
            rate_ratio(0.001, f64::INFINITY),
            Err(BaseError::InvalidPeriod { field: "t_b", .. })
        ));
        assert!(matches!(
            rate_ratio(0.001, 0.0015),
            Err(BaseError::NotIntegerMultiple { .. })
        ));
        assert!(matches!(
            rate_ratio(0.001, 0.0004),
            Err(BaseError::NotIntegerMultiple { .. })
        ));
        let e = rate_ratio(0.001, 0.0015).unwrap_err();
        assert!(e.to_string().contains("t_b"));
    }
}
