//! Where the robot's clock sits against the bridge's: measured, for the report and for the
//! choice of the send point.
//!
//! A robot keeps its own clock, at any phase against the bus's `T_m` grid and drifting (20 ppm
//! sweeps a whole 1 ms period in 50 s). Two things are measured from the states:
//!
//! * the **arrival phase** of each state on the bridge's grid (fraction of `T_m` after the
//!   grid's period start), kept as a histogram of tenths;
//! * the **adoption offset** `tick - p_e - h` of each state, where `p_e` is the bridge period
//!   the echoed command was sent in and `h` how many periods the robot had held it: constant
//!   while the robot's cycle and the bridge's send point keep their order, it moves by one when
//!   drift carries the robot's cycle across the send point, always in the same direction for a
//!   given drift, and by -1 when the robot's host stalls and its dynamics pause (the emulator's).
//!   Changes that keep **reversing** within a short window mean the robot's cycle sits on the
//!   send point, where link jitter decides from period to period which cycle adopts a command;
//!   the bridge then moves its send point away ([`RobotPhase::offset`] says when).

use serde::Serialize;

/// Reversals of the adoption offset's direction within [`CROWD_WINDOW`] periods that make the
/// send point "crowded" (drift and stalls alone move it one way, up to a reversal or two where
/// they meet).
const CROWD_REVERSALS: u32 = 20;
/// Window (periods) over which reversals are counted.
const CROWD_WINDOW: u64 = 500;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PhaseStats {
    /// States by arrival phase on the bridge's grid, in tenths of `T_m` (0-10 %, ..., 90-100 %).
    pub arrival_tenths: [u64; 10],
    /// Arrival phase of the last state (fraction of `T_m`); `null` before the first.
    pub last_arrival_phase: Option<f64>,
    /// Times the adoption offset changed (drift across the send point, a stall, or jitter on
    /// the send point), and how often a change went the other way than the one before.
    pub offset_changes: u64,
    pub offset_reversals: u64,
    /// Times the bridge moved its send point away from the robot's cycle.
    pub send_point_moves: u64,
}

/// The measurement, period by period.
#[derive(Clone, Debug)]
pub struct RobotPhase {
    period_ns: u64,
    offset: Option<i64>,
    /// Direction of the last change (+1, -1; 0 before the first).
    last_dir: i64,
    /// Period of the first reversal counted in the current window, and the reversals since.
    window_start: u64,
    window_reversals: u32,
    stats: PhaseStats,
}

impl RobotPhase {
    pub fn new(period_ns: u64) -> Self {
        Self {
            period_ns: period_ns.max(1),
            offset: None,
            last_dir: 0,
            window_start: 0,
            window_reversals: 0,
            stats: PhaseStats::default(),
        }
    }

    /// A state arrived at `arrival_ns` (the bridge's clock, whose grid starts at multiples of
    /// `T_m`).
    pub fn arrival(&mut self, arrival_ns: u64) {
        let phase = (arrival_ns % self.period_ns) as f64 / self.period_ns as f64;
        let tenth = ((phase * 10.0) as usize).min(9);
        self.stats.arrival_tenths[tenth] += 1;
        self.stats.last_arrival_phase = Some(phase);
    }

    /// The adoption offset of a state received in bridge period `period`; `true` when the
    /// send point is crowded (see the module text), after which the count starts over.
    pub fn offset(&mut self, offset: i64, period: u64) -> bool {
        let Some(old) = self.offset.replace(offset) else {
            return false;
        };
        if old == offset {
            return false;
        }
        self.stats.offset_changes += 1;
        let dir = (offset - old).signum();
        let reversed = self.last_dir != 0 && dir != self.last_dir;
        self.last_dir = dir;
        if !reversed {
            return false;
        }
        self.stats.offset_reversals += 1;
        if period.saturating_sub(self.window_start) > CROWD_WINDOW {
            self.window_start = period;
            self.window_reversals = 0;
        }
        self.window_reversals += 1;
        if self.window_reversals >= CROWD_REVERSALS {
            self.window_reversals = 0;
            self.window_start = period;
            self.last_dir = 0;
            self.stats.send_point_moves += 1;
            return true;
        }
        false
    }

    pub fn stats(&self) -> &PhaseStats {
        &self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrival_phases_fall_into_their_tenths() {
        let mut p = RobotPhase::new(1_000_000);
        p.arrival(5_050_000);
        p.arrival(7_999_999);
        p.arrival(9_300_000);
        assert_eq!(p.stats().arrival_tenths, [1, 0, 0, 1, 0, 0, 0, 0, 0, 1]);
        assert_eq!(p.stats().last_arrival_phase, Some(0.3));
    }

    #[test]
    fn drift_and_stalls_move_the_offset_one_way_and_flicker_is_a_crowded_send_point() {
        let mut p = RobotPhase::new(1_000_000);
        assert!(!p.offset(3, 10));
        assert!(!p.offset(3, 11));
        // Stalls of the robot's host, in quick succession: always down, never crowding.
        for (i, k) in (12..40).enumerate() {
            assert!(!p.offset(2 - i as i64, k));
        }
        assert_eq!(p.stats().offset_reversals, 0);
        // Drift the other way, once: one reversal.
        assert!(!p.offset(-24, 3000));
        assert_eq!(p.stats().offset_reversals, 1);
        // Flicker: reversal after reversal; the CROWD_REVERSALS-th within the window is
        // crowding.
        let mut k = 3001;
        for r in 2..CROWD_REVERSALS {
            let o = if r % 2 == 0 { -25 } else { -24 };
            assert!(!p.offset(o, k), "reversal {r}");
            k += 1;
        }
        let last = if CROWD_REVERSALS.is_multiple_of(2) {
            -25
        } else {
            -24
        };
        assert!(p.offset(last, k));
        assert_eq!(p.stats().send_point_moves, 1);
        // The count starts over.
        assert!(!p.offset(last + 1, k + 1));
        assert!(!p.offset(last, k + 2));
        assert_eq!(
            p.stats().offset_changes,
            29 + u64::from(CROWD_REVERSALS) + 1
        );
    }
}
