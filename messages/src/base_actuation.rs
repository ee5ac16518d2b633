//! Eq. (22): what the base actuators apply over one fast period `T_m`.

use crate::{BaseCommand, PcCommand};

/// The base wrench of one fast period, `F'_b = F_b + F_pc` (eq. 22), and the `F_pc` in it
/// (what the plant reports as `pc_applied`, and the observer accounts in eq. 19). World frame,
/// `[force (N); torque (N m)]` at the base centre of mass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseActuation {
    pub wrench: [f64; 6],
    pub pc: [f64; 6],
}

/// Eq. (22) for the commands a plant holds. `pc_every_period` (`[passivity] application =
/// "fast_rate"`): `F_pc` is the observer's newest command, every `T_m`. Otherwise (`"slow_rate"`,
/// eq. 22 as printed, or the PC off) it is the one the base controller sampled into its command
/// at its last update (zero with the PC off), held with `F_b` for `T_b`. Either way it is added
/// once: the one place where the plant node, the in-process simulation and the bridge's robot
/// side combine the two commands.
pub fn base_actuation(base: &BaseCommand, pc: &PcCommand, pc_every_period: bool) -> BaseActuation {
    let f_pc = if pc_every_period { pc.f_pc } else { base.f_pc };
    BaseActuation {
        wrench: std::array::from_fn(|i| base.f_b[i] + f_pc[i]),
        pc: f_pc,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn commands() -> (BaseCommand, PcCommand) {
        let base = BaseCommand {
            f_b: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            f_pc: [0.5; 6],
            ..BaseCommand::default()
        };
        let pc = PcCommand {
            f_pc: [-0.25; 6],
            ..PcCommand::default()
        };
        (base, pc)
    }

    #[test]
    fn every_period_adds_the_observers_newest_pc_wrench_once() {
        let (base, pc) = commands();
        let a = base_actuation(&base, &pc, true);
        assert_eq!(a.pc, [-0.25; 6]);
        assert_eq!(a.wrench, [0.75, 1.75, 2.75, 3.75, 4.75, 5.75]);
    }

    #[test]
    fn at_the_base_rate_adds_the_sampled_pc_wrench_once() {
        let (base, pc) = commands();
        let a = base_actuation(&base, &pc, false);
        assert_eq!(a.pc, [0.5; 6]);
        assert_eq!(a.wrench, [1.5, 2.5, 3.5, 4.5, 5.5, 6.5]);
    }
}
