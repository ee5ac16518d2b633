use crate::{NodeId, UnitDecl};

/// A declaration set the runners cannot execute.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ScheduleError {
    #[error("`{0}` is declared twice")]
    Twice(NodeId),
    #[error("`{0}` is not declared")]
    Missing(NodeId),
    #[error("`{0}` must run every period (every = 1), it is declared every {1}")]
    PlantNotEveryPeriod(NodeId, u64),
    #[error("`{0}`: every = 0; a period is at least one base period")]
    ZeroPeriod(NodeId),
    #[error(
        "`{unit}` needs `{need}`, which is declared after it (declare in the order of the period)"
    )]
    NeedsLater { unit: NodeId, need: NodeId },
    #[error(
        "`{unit}` needs both `{a}` and `{b}` in one period, which run side by side: the lock-step hand-over is a chain, it has no join"
    )]
    NeedsJoin { unit: NodeId, a: NodeId, b: NodeId },
}

const N: usize = NodeId::ALL.len();

fn slot(id: NodeId) -> usize {
    id as usize
}

/// One period of the schedule: who computes, in which order, who wakes whom.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PeriodPlan {
    order: [NodeId; N],
    len: usize,
    /// Per unit: the unit that hands over to it in lock-step (the plant for the first ones).
    woken_by: [Option<NodeId>; N],
    /// Per unit: it hands over to nobody, so it answers the plant.
    answers: [bool; N],
}

impl PeriodPlan {
    /// The controllers that compute this period, in an order that meets every need.
    pub fn order(&self) -> &[NodeId] {
        &self.order[..self.len]
    }

    pub fn computes(&self, id: NodeId) -> bool {
        id == NodeId::Plant || self.order().contains(&id)
    }

    /// Lock-step: the units `from` wakes when its part of the period is done (the plant: at
    /// the start of the period; a controller that nobody else waits for: the plant).
    pub fn wakes(&self, from: NodeId) -> impl Iterator<Item = NodeId> + '_ {
        let answer = (from != NodeId::Plant && self.answers[slot(from)]).then_some(NodeId::Plant);
        self.order()
            .iter()
            .copied()
            .filter(move |&u| self.woken_by[slot(u)] == Some(from))
            .chain(answer)
    }

    /// Lock-step: the controllers whose answer ends the period, as a mask of their
    /// [`NodeId::answer_id`] bits (the plant's wake-up event ids).
    pub fn plant_waits_for(&self) -> u64 {
        self.order()
            .iter()
            .filter(|u| self.answers[slot(**u)])
            .fold(0, |m, u| m | 1 << u.answer_id())
    }
}

/// The schedule derived from the units' declarations ([`UnitDecl`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    units: [UnitDecl; N],
}

impl Schedule {
    /// Checks the declarations (each unit once, the plant every period, needs declared before
    /// their users, hand-overs that form a chain in every period that can occur).
    pub fn new(decls: &[UnitDecl]) -> Result<Schedule, ScheduleError> {
        let mut seen = [None; N];
        for (i, d) in decls.iter().enumerate() {
            if seen[slot(d.id)].is_some() {
                return Err(ScheduleError::Twice(d.id));
            }
            if d.every == 0 {
                return Err(ScheduleError::ZeroPeriod(d.id));
            }
            seen[slot(d.id)] = Some(i);
        }
        for id in NodeId::ALL {
            seen[slot(id)].ok_or(ScheduleError::Missing(id))?;
        }
        // Each of the four exactly once: four declarations, kept in their given order.
        let units: [UnitDecl; N] = decls
            .try_into()
            .map_err(|_| ScheduleError::Missing(NodeId::Plant))?;
        let plant = units[seen[slot(NodeId::Plant)].unwrap_or(0)];
        if plant.every != 1 {
            return Err(ScheduleError::PlantNotEveryPeriod(
                NodeId::Plant,
                plant.every,
            ));
        }
        for d in decls {
            for &need in d.needs {
                if seen[slot(need)] >= seen[slot(d.id)] {
                    return Err(ScheduleError::NeedsLater { unit: d.id, need });
                }
            }
        }
        let s = Schedule { units };
        // Every combination of the slower units being due or not (at most 2^3).
        for due in 0..1u32 << N {
            s.derive(|d| d.every == 1 || due & (1 << slot(d.id)) != 0)?;
        }
        Ok(s)
    }

    /// The paper's schedule for `ratio = T_b / T_m` ([`crate::paper_units`]).
    pub fn paper(ratio: u64) -> Schedule {
        // The paper's declarations meet every rule above (tested); unchecked here so that a
        // caller with a valid ratio has no error to handle.
        Schedule {
            units: crate::paper_units(ratio.max(1)),
        }
    }

    /// The controllers in their declared order (one that meets every need): the in-process
    /// runner takes their turns in it, each computing where [`PeriodPlan::computes`].
    pub fn controllers(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.units
            .iter()
            .map(|d| d.id)
            .filter(|&id| id != NodeId::Plant)
    }

    /// Whether `from` hands over to `to` in some period (a lock-step node opens a notifier for
    /// each such `to` before its first period).
    pub fn may_wake(&self, from: NodeId, to: NodeId) -> bool {
        (0..1u32 << N).any(|due| {
            self.derive(|d| d.every == 1 || due & (1 << slot(d.id)) != 0)
                .is_ok_and(|p| p.computes(from) && p.wakes(from).any(|t| t == to))
        })
    }

    pub fn unit(&self, id: NodeId) -> &UnitDecl {
        // `new` put every id in; `paper` declares all four.
        self.units
            .iter()
            .find(|d| d.id == id)
            .unwrap_or(&self.units[0])
    }

    /// The plan of period `k`. No allocation: a runner calls it every period.
    pub fn plan(&self, k: u64) -> PeriodPlan {
        // `new` checked every combination of due units, so this cannot fail.
        self.derive(|d| k.is_multiple_of(d.every))
            .unwrap_or(PeriodPlan {
                order: [NodeId::Plant; N],
                len: 0,
                woken_by: [None; N],
                answers: [false; N],
            })
    }

    fn derive(&self, due: impl Fn(&UnitDecl) -> bool) -> Result<PeriodPlan, ScheduleError> {
        let mut p = PeriodPlan {
            order: [NodeId::Plant; N],
            len: 0,
            woken_by: [None; N],
            answers: [false; N],
        };
        for d in self
            .units
            .iter()
            .filter(|d| d.id != NodeId::Plant && due(d))
        {
            // Needs of this period only: a unit that is not due holds its last output.
            let needs = || d.needs.iter().copied().filter(|n| p.computes(*n));
            // Handed over by the last of them in the order, the plant if none.
            let waker = needs()
                .max_by_key(|n| p.order().iter().position(|o| o == n))
                .unwrap_or(NodeId::Plant);
            for other in needs().filter(|&n| n != waker) {
                if !p.reaches(other, waker) {
                    return Err(ScheduleError::NeedsJoin {
                        unit: d.id,
                        a: other,
                        b: waker,
                    });
                }
            }
            p.woken_by[slot(d.id)] = Some(waker);
            p.order[p.len] = d.id;
            p.len += 1;
        }
        for &u in &p.order[..p.len] {
            p.answers[slot(u)] = !p.order().iter().any(|&v| p.woken_by[slot(v)] == Some(u));
        }
        Ok(p)
    }
}

impl PeriodPlan {
    /// `a` comes before `b` on `b`'s chain of hand-overs (so `b` waking means `a` is done).
    fn reaches(&self, a: NodeId, b: NodeId) -> bool {
        let mut at = Some(b);
        while let Some(u) = at {
            if u == a {
                return true;
            }
            at = self.woken_by[slot(u)];
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use NodeId::*;

    fn wakes(p: &PeriodPlan, from: NodeId) -> Vec<NodeId> {
        p.wakes(from).collect()
    }

    #[test]
    fn the_paper_schedule_chains_on_update_periods_and_forks_on_the_others() {
        let s = Schedule::new(&crate::paper_units(500)).unwrap();
        assert_eq!(s, Schedule::paper(500));
        for k in [0, 500, 1000] {
            let p = s.plan(k);
            assert_eq!(p.order(), [Arm, Base, Passivity]);
            assert_eq!(wakes(&p, Plant), [Arm]);
            assert_eq!(wakes(&p, Arm), [Base]);
            assert_eq!(wakes(&p, Base), [Passivity]);
            assert_eq!(wakes(&p, Passivity), [Plant]);
            assert_eq!(p.plant_waits_for(), 1 << Passivity.answer_id());
        }
        for k in [1, 499, 501] {
            let p = s.plan(k);
            assert_eq!(p.order(), [Arm, Passivity]);
            assert!(!p.computes(Base));
            assert_eq!(wakes(&p, Plant), [Arm, Passivity]);
            assert_eq!(wakes(&p, Arm), [Plant]);
            assert_eq!(wakes(&p, Passivity), [Plant]);
            assert_eq!(
                p.plant_waits_for(),
                1 << Arm.answer_id() | 1 << Passivity.answer_id()
            );
        }
        assert_eq!(s.unit(Arm).phase_percent, 20);
        let may = |from| NodeId::ALL.map(|to| s.may_wake(from, to));
        assert_eq!(may(Plant), [false, true, false, true]);
        assert_eq!(may(Arm), [true, false, true, false]);
        assert_eq!(may(Base), [false, false, false, true]);
        assert_eq!(may(Passivity), [true, false, false, false]);
        assert_eq!(s.unit(Base).every, 500);
    }

    #[test]
    fn every_period_rates_run_in_one_chain_when_the_base_runs_every_period() {
        let p = Schedule::new(&crate::paper_units(1)).unwrap().plan(7);
        assert_eq!(p.order(), [Arm, Base, Passivity]);
        assert_eq!(wakes(&p, Arm), [Base]);
    }

    #[test]
    fn declarations_the_runners_cannot_execute_are_refused_by_name() {
        let paper = crate::paper_units(10);
        let mut twice = paper.to_vec();
        twice.push(paper[1]);
        assert_eq!(Schedule::new(&twice), Err(ScheduleError::Twice(Arm)));
        assert_eq!(
            Schedule::new(&paper[..3]),
            Err(ScheduleError::Missing(Passivity))
        );
        let mut slow_plant = paper;
        slow_plant[0].every = 2;
        assert_eq!(
            Schedule::new(&slow_plant),
            Err(ScheduleError::PlantNotEveryPeriod(Plant, 2))
        );
        let mut zero = paper;
        zero[2].every = 0;
        assert_eq!(Schedule::new(&zero), Err(ScheduleError::ZeroPeriod(Base)));
        let mut later = paper;
        later[1].needs = &[Passivity];
        assert_eq!(
            Schedule::new(&later),
            Err(ScheduleError::NeedsLater {
                unit: Arm,
                need: Passivity
            })
        );
        // The observer needing the arm and the base, with the base not waiting for the arm:
        // two branches from the plant meet at the observer.
        let mut join = paper;
        join[2].needs = &[];
        join[3].needs = &[Arm, Base];
        let e = Schedule::new(&join).unwrap_err();
        assert_eq!(
            e,
            ScheduleError::NeedsJoin {
                unit: Passivity,
                a: Arm,
                b: Base
            }
        );
        assert!(e.to_string().contains("no join"));
    }

    #[test]
    fn a_need_of_a_unit_that_is_not_due_is_held_not_waited_for() {
        // The observer needs the base; between the base's updates it holds the base's command
        // and is woken by the plant directly.
        let s = Schedule::paper(4);
        assert_eq!(s.plan(4).wakes(Base).collect::<Vec<_>>(), [Passivity]);
        assert_eq!(s.plan(5).wakes(Plant).collect::<Vec<_>>(), [Arm, Passivity]);
    }
}
