use crate::NodeId;

/// What a unit declares about its place in time; the schedule is derived from these alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UnitDecl {
    pub id: NodeId,
    /// Its period in base periods `T_m`: it computes in periods `k` with `k % every == 0`.
    pub every: u64,
    /// Real time: where on the grid it reads its inputs, in percent of `T_m` after the plant
    /// publishes the state of the period (its own period's start for `every > 1`).
    pub phase_percent: u64,
    /// Units whose output of the same period it needs (the plant's state is always needed and
    /// implied). An input it only holds from an earlier period is not listed.
    pub needs: &'static [NodeId],
}

/// The paper's loop, with `ratio = T_b / T_m` (500 for 2 Hz against 1 kHz):
/// * the arm's Cartesian PD (eq. 15) every `T_m` on this period's state;
/// * the base PD with the coupling term `J_b^T F_m` (eq. 16) every `T_b`, on this period's state
///   and this period's arm wrench `F_m`; the PC force it adds is the one held from before;
/// * the passivity observer and controller (eqs. 19-21) every `T_m`, on this period's state and
///   the base command of this period (held between updates);
/// * the plant (eq. 1) publishes first and integrates last, under what it holds.
///
/// Phases: the arm reads 20 % into the period, the base and the observer 40 %, so each
/// normally sees this period's state and the plant next period sees their commands.
pub fn paper_units(ratio: u64) -> [UnitDecl; 4] {
    [
        UnitDecl {
            id: NodeId::Plant,
            every: 1,
            phase_percent: 0,
            needs: &[],
        },
        UnitDecl {
            id: NodeId::Arm,
            every: 1,
            phase_percent: 20,
            needs: &[],
        },
        UnitDecl {
            id: NodeId::Base,
            every: ratio,
            phase_percent: 40,
            needs: &[NodeId::Arm],
        },
        UnitDecl {
            id: NodeId::Passivity,
            every: 1,
            phase_percent: 40,
            needs: &[NodeId::Base],
        },
    ]
}
