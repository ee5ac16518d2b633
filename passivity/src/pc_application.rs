//! Where the PC force enters the base actuators, eq. (22).

use serde::{Deserialize, Serialize};

/// How the PC force reaches the base. The PO/PC always run every `T_m`; this only selects
/// where the stack adds `F_pc`: the base controller unit (`base_ctrl::BaseUnit`) samples it into
/// its command for `SlowRate`, the plant adds it every period for `FastRate`. Either way the
/// plant reports what it applied and the observer accounts that (eq. 19).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PcApplication {
    /// `"slow_rate"`, eq. (22) as printed: `F'_b(k_b) = F_b(k_b) + F_pc(k_b)`. The base
    /// controller samples `F_pc` at its update ticks (`k % n == 0`) and holds it with `F_b`
    /// for `n` fast ticks. `F_pc` is sized to dissipate the deficit in one `T_m`, so holding
    /// it dissipates roughly `n` times that, or injects energy if `xdot` reverses during the
    /// hold: on the paper scenario the loop diverges within a second.
    SlowRate,
    /// `"fast_rate"` (default): `F_pc(k)` is added at every fast tick at the base actuators,
    /// the classic TDPA form that eq. (19)'s `beta(k-1) xdot(k-1)^2 T_m` term assumes. This is
    /// the one that reproduces the paper's Fig. 10.
    #[default]
    FastRate,
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::de::IntoDeserializer;
    use serde::de::value::{Error as DeError, StrDeserializer};

    #[test]
    fn serde_names() {
        for (name, mode) in [
            ("slow_rate", PcApplication::SlowRate),
            ("fast_rate", PcApplication::FastRate),
        ] {
            let d: StrDeserializer<'_, DeError> = name.into_deserializer();
            assert_eq!(PcApplication::deserialize(d), Ok(mode));
        }
        assert_eq!(PcApplication::default(), PcApplication::FastRate);
    }
}
