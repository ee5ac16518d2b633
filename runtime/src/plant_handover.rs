//! The robot side's wake-ups, for the plant node and the hardware bridge alike: in lock-step,
//! whom to wake at the start of a period and whose answers end it (from the schedule,
//! [`schedule::PeriodPlan`]); in real time with `--trigger state`, whom the event "a state is
//! published" starts.

use anyhow::Result;
use schedule::{NodeId, Schedule};
use transport::{Bus, Listen, Notify, Transport};

pub struct PlantHandover<B: Transport = Bus> {
    schedule: Schedule,
    /// A notifier for each unit the robot side wakes in some period (lock-step), or for each
    /// unit of period `T_m` (real time, the state event).
    to: [Option<B::Notifier>; NodeId::ALL.len()],
    /// Lock-step only: where the controllers' answers arrive.
    answers: Option<B::Listener>,
}

impl<B: Transport> PlantHandover<B> {
    /// Lock-step: notifiers for whom the schedule lets the plant wake, and its listener.
    pub fn lockstep(setup: &scenario::Setup, bus: &B) -> Result<Self> {
        let schedule = setup.schedule();
        let to = Self::notifiers(bus, |t| schedule.may_wake(NodeId::Plant, t))?;
        Ok(Self {
            answers: Some(bus.listener(NodeId::Plant)?),
            schedule,
            to,
        })
    }

    /// Real time with `--trigger state`: notifiers for the controllers that run every `T_m`.
    pub fn state_event(setup: &scenario::Setup, bus: &B) -> Result<Self> {
        let schedule = setup.schedule();
        let to = Self::notifiers(bus, |t| t != NodeId::Plant && schedule.unit(t).every == 1)?;
        Ok(Self {
            answers: None,
            schedule,
            to,
        })
    }

    fn notifiers(
        bus: &B,
        wanted: impl Fn(NodeId) -> bool,
    ) -> Result<[Option<B::Notifier>; NodeId::ALL.len()]> {
        let mut to: [Option<B::Notifier>; NodeId::ALL.len()] = Default::default();
        for (slot, target) in to.iter_mut().zip(NodeId::ALL) {
            if wanted(target) {
                *slot = Some(bus.notifier(target)?);
            }
        }
        Ok(to)
    }

    /// Lock-step: wakes the units that start period `k`; returns the answers that end it (a
    /// mask of [`NodeId::answer_id`] bits, as [`Listen::wait_ids`] reports them).
    pub fn start_period(&self, k: u64) -> Result<u64> {
        let plan = self.schedule.plan(k);
        for t in plan.wakes(NodeId::Plant) {
            if let Some(n) = &self.to[t as usize] {
                n.notify()?;
            }
        }
        Ok(plan.plant_waits_for())
    }

    /// Real time: a state is published; every unit it starts is woken.
    pub fn announce_state(&self) -> Result<()> {
        for n in self.to.iter().flatten() {
            n.notify()?;
        }
        Ok(())
    }

    /// Lock-step: the answers that arrived within `timeout` (a mask of event-id bits).
    pub fn wait_answers(&self, timeout: std::time::Duration) -> Result<u64> {
        match &self.answers {
            Some(l) => Ok(l.wait_ids(timeout)?),
            None => anyhow::bail!("no answers are awaited in real time"),
        }
    }
}
