//! Zero-order hold between slow-controller updates (Sec. II-C: `T_b = n T_m`, `k = k_m T_m =
//! k_b T_b`).

use crate::error::BaseError;

/// Holds the last slow-rate value for the fast ticks in between updates.
///
/// Fast tick `k` (`T_m` periods since start) is an update tick iff `k % n == 0`, i.e. the slow
/// controller's `k_b = k / n`. Before the first update tick the initial value is held (so a
/// run should start at `k = 0`). Calling twice with the same update tick recomputes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZeroOrderHold<T: Copy> {
    n: u32,
    held: T,
    updated: bool,
}

impl<T: Copy> ZeroOrderHold<T> {
    /// `n = T_b / T_m ≥ 1` (see [`crate::rate_ratio`]); `initial` is held until the first update.
    pub fn new(n: u32, initial: T) -> Result<Self, BaseError> {
        if n == 0 {
            return Err(BaseError::InvalidRatio {
                field: "n",
                value: n,
            });
        }
        Ok(Self {
            n,
            held: initial,
            updated: false,
        })
    }

    /// The ratio `n`.
    pub fn ratio(&self) -> u32 {
        self.n
    }

    /// Whether fast tick `k` is an update tick of the slow controller (`k % n == 0`).
    pub fn is_update_tick(&self, k: u64) -> bool {
        k.is_multiple_of(u64::from(self.n))
    }

    /// At fast tick `k`: on an update tick stores `compute()`, otherwise leaves the held value
    /// (`compute` is not called). Returns the value valid for this tick.
    pub fn sample(&mut self, k: u64, compute: impl FnOnce() -> T) -> T {
        self.updated = self.is_update_tick(k);
        if self.updated {
            self.held = compute();
        }
        self.held
    }

    /// The currently held value.
    pub fn held(&self) -> T {
        self.held
    }

    /// Whether the last [`Self::sample`] call was an update.
    pub fn updated(&self) -> bool {
        self.updated
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn updates_every_n_and_holds() {
        let mut h = ZeroOrderHold::new(3, -1.0).unwrap();
        let mut seen = Vec::new();
        for k in 0..8_u64 {
            let v = h.sample(k, || k as f64 * 10.0);
            seen.push((v, h.updated()));
        }
        let expected = [
            (0.0, true),
            (0.0, false),
            (0.0, false),
            (30.0, true),
            (30.0, false),
            (30.0, false),
            (60.0, true),
            (60.0, false),
        ];
        assert_eq!(seen, expected);
        assert_eq!(h.held(), 60.0);
    }

    #[test]
    fn holds_initial_before_first_update_and_n1_always_updates() {
        let mut h = ZeroOrderHold::new(4, 7.0).unwrap();
        assert_eq!(h.sample(5, || 1.0), 7.0);
        assert!(!h.updated());
        let mut h1 = ZeroOrderHold::new(1, 0.0).unwrap();
        for k in 0..5_u64 {
            assert_eq!(h1.sample(k, || k as f64), k as f64);
            assert!(h1.updated());
        }
    }

    #[test]
    fn zero_ratio_rejected() {
        assert_eq!(
            ZeroOrderHold::new(0, 0.0).unwrap_err(),
            BaseError::InvalidRatio {
                field: "n",
                value: 0
            }
        );
    }
}
