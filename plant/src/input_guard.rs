//! The plant's watchdog on its three inputs: fresh commands pass, a stale or dead input is
//! replaced by the [`SafeState`] (latched until the end of the run).
//!
//! Latched because the observer's energy account (eq. 19) no longer matches what acted on the
//! base once a damper replaced the base command; resuming the controllers from that point
//! would start from a wrong account.

use crate::SafeState;
use messages::{ArmCommand, BaseCommand, PcCommand, PlantState};
use serde::Serialize;

/// One of the plant's inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Input {
    Arm = 0,
    Base = 1,
    Passivity = 2,
}

impl Input {
    pub const ALL: [Input; 3] = [Input::Arm, Input::Base, Input::Passivity];
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SafeReason {
    /// No fresh message within the input's limit.
    Stale,
    /// The supervisor (launcher) saw the sending node die.
    Dead,
}

/// When the plant put an input into the safe state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SafeEvent {
    pub input: Input,
    pub reason: SafeReason,
    /// Plant period in which the safe command first acted.
    pub tick: u64,
    pub t_s: f64,
    /// Monotonic clock at that moment (ns; 0 on virtual time).
    pub stamp_ns: u64,
}

/// Freshness of the three inputs and the latch.
#[derive(Clone, Debug)]
pub struct InputGuard {
    safe: SafeState,
    /// Periods without a fresh message after which an input is stale (`None`: not watched).
    limit: [Option<u64>; 3],
    last_fresh: [u64; 3],
    events: [Option<SafeEvent>; 3],
}

impl InputGuard {
    /// `limits` in plant periods per input (`None` for an input that does not act, e.g. the PC
    /// when it is disabled).
    pub fn new(safe: SafeState, limits: [Option<u64>; 3]) -> Self {
        Self {
            safe,
            limit: limits,
            last_fresh: [0; 3],
            events: [None; 3],
        }
    }

    /// A fresh message of `input` arrived in period `tick`.
    pub fn fresh(&mut self, input: Input, tick: u64) {
        self.last_fresh[input as usize] = tick;
    }

    fn trip(&mut self, input: Input, reason: SafeReason, s: &PlantState, stamp_ns: u64) {
        let slot = &mut self.events[input as usize];
        if slot.is_none() && self.limit[input as usize].is_some() {
            *slot = Some(SafeEvent {
                input,
                reason,
                tick: s.tick,
                t_s: s.t_s,
                stamp_ns,
            });
        }
    }

    /// The supervisor says the node behind `input` died.
    pub fn dead(&mut self, input: Input, s: &PlantState, stamp_ns: u64) {
        self.trip(input, SafeReason::Dead, s, stamp_ns);
    }

    /// Latches every input that went stale by the period of `s`.
    pub fn check(&mut self, s: &PlantState, stamp_ns: u64) {
        for input in Input::ALL {
            if let Some(limit) = self.limit[input as usize]
                && s.tick.saturating_sub(self.last_fresh[input as usize]) > limit
            {
                self.trip(input, SafeReason::Stale, s, stamp_ns);
            }
        }
    }

    pub fn is_safe(&self, input: Input) -> bool {
        self.events[input as usize].is_some()
    }

    /// Bit per input in the safe state (bit 0 arm, 1 base, 2 passivity).
    pub fn mask(&self) -> u32 {
        Input::ALL
            .iter()
            .filter(|&&i| self.is_safe(i))
            .map(|&i| 1 << i as u32)
            .sum()
    }

    pub fn events(&self) -> impl Iterator<Item = &SafeEvent> {
        self.events.iter().flatten()
    }

    /// The commands for the period of `s`: the held ones, or the safe state for latched
    /// inputs. A stale or dead observer takes the base with it: without the PC the slow base
    /// loop is not passive, so the base goes to the damping hold too.
    pub fn commands(
        &self,
        s: &PlantState,
        held: (Option<ArmCommand>, Option<BaseCommand>, Option<PcCommand>),
    ) -> (ArmCommand, BaseCommand, PcCommand) {
        let (arm, base, pc) = held;
        let arm = if self.is_safe(Input::Arm) {
            self.safe.arm_command(s)
        } else {
            arm.unwrap_or_default()
        };
        if self.is_safe(Input::Base) || self.is_safe(Input::Passivity) {
            (arm, self.safe.base_command(s), PcCommand::default())
        } else {
            (arm, base.unwrap_or_default(), pc.unwrap_or_default())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(tick: u64) -> PlantState {
        PlantState {
            tick,
            t_s: tick as f64 * 1e-3,
            ..PlantState::default()
        }
    }

    #[test]
    fn stale_after_the_limit_and_latched() {
        let mut g = InputGuard::new(SafeState::default(), [Some(5), Some(2500), None]);
        for k in 0..=5 {
            g.check(&at(k), 0);
        }
        assert_eq!(
            g.mask(),
            0,
            "5 periods without news is still within the limit"
        );
        g.check(&at(6), 0);
        assert_eq!(g.mask(), 1);
        g.fresh(Input::Arm, 7);
        g.check(&at(7), 0);
        assert!(g.is_safe(Input::Arm), "latched");
        let e: Vec<_> = g.events().collect();
        assert_eq!((e[0].tick, e[0].reason), (6, SafeReason::Stale));
        // An input that is not watched never trips, even when told it died.
        g.dead(Input::Passivity, &at(8), 0);
        assert!(!g.is_safe(Input::Passivity));
        g.dead(Input::Base, &at(9), 123);
        assert_eq!(g.mask(), 3);
        let e = g.events().nth(1).copied().unwrap();
        assert_eq!((e.reason, e.stamp_ns), (SafeReason::Dead, 123));
    }
}
