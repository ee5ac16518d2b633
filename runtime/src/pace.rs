//! `--pace FACTOR`: simulated time paced to wall time so that a person can watch a run
//! (`1.0`: real time, `0.5`: half speed). Each period waits for its own absolute deadline,
//! `start + t_s / FACTOR`, so a late period does not push the later ones back (no drift).

use serde_json::{Value, json};
use std::time::{Duration, Instant};

/// Waits for the deadlines and keeps how late the periods were.
pub struct Pacer {
    start: Instant,
    factor: f64,
    periods: u64,
    late: u64,
    max_late_s: f64,
    sum_late_s: f64,
}

/// Late by more than this: counted as a late period (a sleep wakes some tens of us late).
const LATE_S: f64 = 1e-3;

impl Pacer {
    /// Starts the clock now; `factor` is positive and finite (checked by the flag's parser).
    pub fn new(factor: f64) -> Self {
        Self {
            start: Instant::now(),
            factor,
            periods: 0,
            late: 0,
            max_late_s: 0.0,
            sum_late_s: 0.0,
        }
    }

    /// Waits until simulated time `t_s` is due, and notes how late it was when it woke.
    pub fn wait_until(&mut self, t_s: f64) {
        let due = self.start + Duration::from_secs_f64((t_s / self.factor).max(0.0));
        let now = Instant::now();
        if now < due {
            std::thread::sleep(due - now);
        }
        let late = Instant::now().saturating_duration_since(due).as_secs_f64();
        self.periods += 1;
        self.sum_late_s += late;
        self.max_late_s = self.max_late_s.max(late);
        if late > LATE_S {
            self.late += 1;
        }
    }

    /// `summary.json`'s `pace`: the factor and how late the periods woke after their deadline.
    pub fn report(&self) -> Value {
        let mean = (self.periods > 0).then(|| self.sum_late_s / self.periods as f64);
        json!({
            "factor": self.factor,
            "periods": self.periods,
            "late_periods": self.late,
            "late_threshold_s": LATE_S,
            "max_lateness_s": (self.periods > 0).then_some(self.max_late_s),
            "mean_lateness_s": mean,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deadlines_are_absolute_so_a_late_period_does_not_shift_the_next() {
        let mut p = Pacer::new(1.0);
        std::thread::sleep(Duration::from_millis(30));
        // 10 ms was due 20 ms ago: no wait, counted late.
        p.wait_until(0.010);
        assert_eq!(p.late, 1);
        // 60 ms is still ahead of the start by absolute time, not 10 ms after "now".
        p.wait_until(0.060);
        let waited = p.start.elapsed();
        assert!(waited >= Duration::from_millis(60), "{waited:?}");
        assert_eq!(p.periods, 2);
    }
}
