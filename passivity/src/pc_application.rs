//! Where the PC force enters the base actuators, eq. (22).

use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

/// How the PC force reaches the base. The PO/PC always run every `T_m`; this only selects
/// which `F_pc` the caller adds to the base command. Whatever is chosen, the caller must
/// feed the force actually applied back as `f_pc_applied_prev` next tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PcApplication {
    /// `"slow_rate"`, eq. (22) as printed: `F'_b(k_b) = F_b(k_b) + F_pc(k_b)`. The base
    /// controller samples `F_pc` at its update ticks (`k % n == 0`) and holds it with `F_b`
    /// for `n` fast ticks. Note: `F_pc` is sized to dissipate the deficit in one `T_m`, so
    /// holding it dissipates roughly `n` times that (or injects energy if `ẋ` reverses during
    /// the hold); the observer accounts for whatever actually happens.
    #[default]
    SlowRate,
    /// `"fast_rate"`: `F_pc(k)` is added at every fast tick at the base actuators, the
    /// classic TDPA form assumed by eq. (19)'s `β(k−1) ẋ(k−1)² T_m` term.
    FastRate,
}

impl PcApplication {
    /// See [`applied_pc`].
    pub fn applied(
        self,
        k: u64,
        n: u32,
        f_pc_now: &Vector6<f64>,
        held: &Vector6<f64>,
    ) -> Vector6<f64> {
        applied_pc(self, k, n, f_pc_now, held)
    }
}

/// PC force to add to the base command at fast tick `k` (`n = T_b / T_m`).
///
/// `FastRate`: `f_pc_now`. `SlowRate`: `f_pc_now` on update ticks (`k % n == 0`), else
/// `held` (the value this function returned on the previous tick). `n = 0` is treated as 1.
/// Store the result as the next `held` and pass it as `f_pc_applied_prev` next tick.
pub fn applied_pc(
    mode: PcApplication,
    k: u64,
    n: u32,
    f_pc_now: &Vector6<f64>,
    held: &Vector6<f64>,
) -> Vector6<f64> {
    match mode {
        PcApplication::FastRate => *f_pc_now,
        PcApplication::SlowRate => {
            if k % u64::from(n.max(1)) == 0 {
                *f_pc_now
            } else {
                *held
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::de::IntoDeserializer;
    use serde::de::value::{Error as DeError, StrDeserializer};

    #[test]
    fn slow_rate_samples_and_holds_fast_rate_passes_through() {
        let mut held = Vector6::zeros();
        let mut out = Vec::new();
        for k in 0..5_u64 {
            let now = Vector6::repeat(k as f64);
            held = applied_pc(PcApplication::SlowRate, k, 2, &now, &held);
            out.push(held[0]);
            let fast = PcApplication::FastRate.applied(k, 2, &now, &Vector6::zeros());
            assert_eq!(fast, now);
        }
        assert_eq!(out, [0.0, 0.0, 2.0, 2.0, 4.0]);
        let now = Vector6::repeat(3.0);
        assert_eq!(
            applied_pc(PcApplication::SlowRate, 7, 0, &now, &Vector6::zeros()),
            now
        );
    }

    #[test]
    fn serde_names() {
        let d: StrDeserializer<'_, DeError> = "slow_rate".into_deserializer();
        assert_eq!(
            PcApplication::deserialize(d).unwrap(),
            PcApplication::SlowRate
        );
        let d: StrDeserializer<'_, DeError> = "fast_rate".into_deserializer();
        assert_eq!(
            PcApplication::deserialize(d).unwrap(),
            PcApplication::FastRate
        );
        let d: StrDeserializer<'_, DeError> = "FastRate".into_deserializer();
        assert!(PcApplication::deserialize(d).is_err());
    }
}
