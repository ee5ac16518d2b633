//! Timing of a periodic loop, measured instead of assumed: wake-up latency against the absolute
//! deadline, compute time, deadline misses. Histograms, not stored samples, so a loop of any
//! length costs the same memory and recording a cycle never allocates.

use hdrhistogram::Histogram;

/// Statistics of one loop. Times in nanoseconds inside, microseconds in the report.
pub struct LoopStats {
    name: &'static str,
    wake: Histogram<u64>,
    compute: Histogram<u64>,
    latency: Histogram<u64>,
    cycles: u64,
    misses: u64,
    /// Periods not run at all: the loop woke a whole period or more late and went on from the
    /// current period ([`crate::deadline::skip_missed`]).
    skipped: u64,
    /// Wake-up of the last cycle (ns), and the longest span between two wake-ups with the
    /// wake-up that ended it: a loop woken by an event measures its wake-up against the
    /// newest state's stamp, which hides a spell in which it did not run at all.
    last_woke: Option<u64>,
    longest_gap: Option<(u64, u64)>,
}

fn histogram() -> Result<Histogram<u64>, crate::TransportError> {
    // 1 ns to 10 s at 3 significant digits; fixed size, so recording never resizes.
    Histogram::new_with_bounds(1, 10_000_000_000, 3).map_err(|e| crate::error::err("histogram", e))
}

impl LoopStats {
    pub fn new(name: &'static str) -> Result<Self, crate::TransportError> {
        Ok(Self {
            name,
            wake: histogram()?,
            compute: histogram()?,
            latency: histogram()?,
            cycles: 0,
            misses: 0,
            skipped: 0,
            last_woke: None,
            longest_gap: None,
        })
    }

    fn woke(&mut self, woke_ns: u64) {
        if let Some(last) = self.last_woke {
            let gap = woke_ns.saturating_sub(last);
            if self.longest_gap.is_none_or(|(g, _)| gap > g) {
                self.longest_gap = Some((gap, woke_ns));
            }
        }
        self.last_woke = Some(woke_ns);
    }

    /// One cycle: woke at `woke_ns` for `deadline_ns`, finished its work at `done_ns`; a cycle
    /// whose work ends after the next deadline (`deadline_ns + period_ns`) is a miss.
    pub fn cycle(&mut self, deadline_ns: u64, woke_ns: u64, done_ns: u64, period_ns: u64) {
        self.cycles += 1;
        self.woke(woke_ns);
        let _ = self.wake.record(woke_ns.saturating_sub(deadline_ns).max(1));
        let _ = self.compute.record(done_ns.saturating_sub(woke_ns).max(1));
        if done_ns > deadline_ns + period_ns {
            self.misses += 1;
        }
    }

    /// A period that went by without its input.
    pub fn miss(&mut self) {
        self.cycles += 1;
        self.misses += 1;
    }

    /// `n` periods skipped after an overrun or a stall (not replayed).
    pub fn skip(&mut self, n: u64) {
        self.skipped += n;
    }

    pub fn skipped(&self) -> u64 {
        self.skipped
    }

    /// Compute time only (lock-step loops have no deadline).
    pub fn work(&mut self, start_ns: u64, done_ns: u64) {
        self.cycles += 1;
        let _ = self.compute.record(done_ns.saturating_sub(start_ns).max(1));
    }

    /// A latency sample (e.g. state published to torque published).
    pub fn latency(&mut self, ns: u64) {
        let _ = self.latency.record(ns.max(1));
    }

    /// The report: cycles, misses, skipped periods, and p50 / p99 / max in microseconds. The
    /// on-time fraction counts a skipped period as a period not on time.
    pub fn to_json(&self) -> serde_json::Value {
        let periods = self.cycles + self.skipped;
        let q = |h: &Histogram<u64>| {
            if h.is_empty() {
                serde_json::Value::Null
            } else {
                serde_json::json!({
                    "p50_us": h.value_at_quantile(0.5) as f64 / 1e3,
                    "p99_us": h.value_at_quantile(0.99) as f64 / 1e3,
                    "p999_us": h.value_at_quantile(0.999) as f64 / 1e3,
                    "max_us": h.max() as f64 / 1e3,
                })
            }
        };
        serde_json::json!({
            "node": self.name,
            "cycles": self.cycles,
            "deadline_misses": self.misses,
            "skipped_periods": self.skipped,
            "on_time_fraction": if periods > 0 { 1.0 - (self.misses + self.skipped) as f64 / periods as f64 } else { 1.0 },
            "wake_latency": q(&self.wake),
            "compute": q(&self.compute),
            "state_to_torque_latency": q(&self.latency),
            // Null: fewer than two cycles (or lock-step, which has no wake-ups).
            "longest_gap_us": self.longest_gap.map(|(g, _)| g as f64 / 1e3),
            "longest_gap_end_ns": self.longest_gap.map(|(_, t)| t),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skipped_periods_count_against_the_on_time_fraction() {
        let mut s = LoopStats::new("t").unwrap();
        let t = 1_000_000;
        for k in 0..8 {
            s.cycle(k * t, k * t + 10, k * t + 20, t);
        }
        s.cycle(8 * t, 8 * t + 10, 9 * t + 1, t); // overran into the next period
        s.skip(1);
        let j = s.to_json();
        assert_eq!(j["cycles"], 9);
        assert_eq!(j["deadline_misses"], 1);
        assert_eq!(j["skipped_periods"], 1);
        assert!((j["on_time_fraction"].as_f64().unwrap() - 0.8).abs() < 1e-12);
    }

    #[test]
    fn the_longest_span_without_a_cycle_is_reported_with_its_end() {
        let mut s = LoopStats::new("t").unwrap();
        assert!(s.to_json()["longest_gap_us"].is_null());
        let t = 1_000_000;
        // Woken by events: each wake-up on time against its state, but none for 80 periods.
        for w in [0, t, 2 * t, 82 * t, 83 * t] {
            s.cycle(w, w + 5_000, w + 6_000, t);
        }
        let j = s.to_json();
        assert_eq!(j["longest_gap_us"], 80_000.0);
        assert_eq!(j["longest_gap_end_ns"], 82 * t + 5_000);
    }
}
