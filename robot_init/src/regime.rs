//! Which of the paper's three regimes a written scenario runs: the base controller at the
//! arm's rate (`T_b = T_m`, Fig. 2's continuous-time stand-in), at its own slow rate without
//! the PC (Fig. 3), or with the PC of eqs. (19)-(22) (Fig. 10). The gains are the same in all
//! three, designed for the slow `T_b`, as the paper scenarios keep them.

/// The regime.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Regime {
    /// `t_b_s = t_m_s`, PC off.
    SingleRate,
    /// `t_b_s` the slow period, PC off (the observer still runs and records).
    MultiRate,
    /// `t_b_s` the slow period, PC on (exact observer, spring budget).
    #[default]
    MultiRatePc,
}

impl Regime {
    /// The names `--regime` takes.
    pub const NAMES: [&'static str; 3] = ["single-rate", "multi-rate", "multi-rate-pc"];

    pub fn name(self) -> &'static str {
        match self {
            Regime::SingleRate => Self::NAMES[0],
            Regime::MultiRate => Self::NAMES[1],
            Regime::MultiRatePc => Self::NAMES[2],
        }
    }

    pub fn parse(s: &str) -> Option<Regime> {
        [Regime::SingleRate, Regime::MultiRate, Regime::MultiRatePc]
            .into_iter()
            .find(|r| r.name() == s)
    }

    /// `t_b_s` the scenario runs at, for the slow period `t_b_s`.
    pub fn run_t_b(self, t_m_s: f64, t_b_s: f64) -> f64 {
        match self {
            Regime::SingleRate => t_m_s,
            _ => t_b_s,
        }
    }

    pub fn pc_enabled(self) -> bool {
        self == Regime::MultiRatePc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for n in Regime::NAMES {
            assert_eq!(Regime::parse(n).map(Regime::name), Some(n));
        }
        assert_eq!(Regime::parse("pc"), None);
    }
}
