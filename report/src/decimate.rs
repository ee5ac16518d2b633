//! Streaming min/max decimation of many time series sharing one time column.
//!
//! A plot a thousand pixels wide cannot show 300 000 samples, and handing them
//! all to plotters is slow. Rows are grouped in consecutive buckets; each bucket
//! keeps, per series, its minimum and maximum sample (with their times), so
//! spikes and envelopes survive. When the bucket count reaches its cap,
//! neighbouring buckets are merged pairwise and the bucket length doubles, so
//! memory stays bounded without knowing the row count in advance.
//! Non-finite samples are skipped; rows whose time is non-finite are dropped.

/// Extremes of one series inside one bucket.
#[derive(Clone, Copy, Debug)]
struct Extremes {
    t_lo: f64,
    lo: f64,
    t_hi: f64,
    hi: f64,
}

impl Extremes {
    fn merge(self, other: Self) -> Self {
        let (t_lo, lo) = if other.lo < self.lo {
            (other.t_lo, other.lo)
        } else {
            (self.t_lo, self.lo)
        };
        let (t_hi, hi) = if other.hi > self.hi {
            (other.t_hi, other.hi)
        } else {
            (self.t_hi, self.hi)
        };
        Self { t_lo, lo, t_hi, hi }
    }
}

/// Bounded-memory min/max decimator; see the module docs.
#[derive(Debug)]
pub(crate) struct MinMaxDecimator {
    n_series: usize,
    max_buckets: usize,
    rows_per_bucket: u64,
    rows_in_last: u64,
    /// Bucket-major: bucket `b`, series `s` is at `b * n_series + s`.
    buckets: Vec<Option<Extremes>>,
    t_min: f64,
    t_max: f64,
}

impl MinMaxDecimator {
    /// `max_buckets` is rounded up to an even number of at least 2.
    pub(crate) fn new(n_series: usize, max_buckets: usize) -> Self {
        let max_buckets = max_buckets.max(2).next_multiple_of(2);
        Self {
            n_series,
            max_buckets,
            rows_per_bucket: 1,
            rows_in_last: 0,
            buckets: Vec::with_capacity(max_buckets * n_series),
            t_min: f64::INFINITY,
            t_max: f64::NEG_INFINITY,
        }
    }

    /// Adds one row: its time and one value per series (extra values are ignored).
    pub(crate) fn push(&mut self, t: f64, values: &[f64]) {
        if !t.is_finite() {
            return;
        }
        self.t_min = self.t_min.min(t);
        self.t_max = self.t_max.max(t);
        if self.buckets.is_empty() || self.rows_in_last == self.rows_per_bucket {
            if self.buckets.len() == self.max_buckets * self.n_series {
                self.compact();
            }
            self.buckets
                .extend(std::iter::repeat_n(None, self.n_series));
            self.rows_in_last = 0;
        }
        self.rows_in_last += 1;
        let start = self.buckets.len() - self.n_series;
        for (slot, &v) in self.buckets[start..].iter_mut().zip(values) {
            if !v.is_finite() {
                continue;
            }
            let point = Extremes {
                t_lo: t,
                lo: v,
                t_hi: t,
                hi: v,
            };
            *slot = Some(slot.map_or(point, |e| e.merge(point)));
        }
    }

    /// Merges buckets pairwise; called only when every bucket is full.
    fn compact(&mut self) {
        let n = self.n_series;
        let pairs = self.buckets.len() / (2 * n);
        for p in 0..pairs {
            for s in 0..n {
                let a = self.buckets[2 * p * n + s];
                let b = self.buckets[(2 * p + 1) * n + s];
                self.buckets[p * n + s] = match (a, b) {
                    (Some(a), Some(b)) => Some(a.merge(b)),
                    (a, b) => a.or(b),
                };
            }
        }
        self.buckets.truncate(pairs * n);
        self.rows_per_bucket *= 2;
    }

    /// Finite time range seen, or `None` when no row had a finite time.
    pub(crate) fn time_range(&self) -> Option<(f64, f64)> {
        (self.t_min <= self.t_max).then_some((self.t_min, self.t_max))
    }

    /// The decimated polyline of series `s`, in time order within each bucket.
    pub(crate) fn series(&self, s: usize) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(2 * self.buckets.len() / self.n_series.max(1));
        if s >= self.n_series {
            return out;
        }
        for e in self.buckets.iter().skip(s).step_by(self.n_series).flatten() {
            let (first, second) = if e.t_lo <= e.t_hi {
                ((e.t_lo, e.lo), (e.t_hi, e.hi))
            } else {
                ((e.t_hi, e.hi), (e.t_lo, e.lo))
            };
            out.push(first);
            if second != first {
                out.push(second);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_extremes_and_bounds_memory() {
        let mut d = MinMaxDecimator::new(2, 100);
        let n = 100_000;
        for i in 0..n {
            let t = i as f64 * 1e-3;
            let spike = if i == 54_321 { 1000.0 } else { 0.0 };
            let v = (t * 3.0).sin() + spike;
            let w = if i % 7 == 0 { f64::NAN } else { -v };
            d.push(t, &[v, w]);
        }
        d.push(f64::NAN, &[5000.0, 5000.0]);
        assert!(d.buckets.len() <= 100 * 2);
        let a = d.series(0);
        assert!(a.len() <= 200 && a.len() >= 100, "{}", a.len());
        assert!(
            a.iter()
                .any(|&(t, v)| v > 999.0 && (t - 54.321).abs() < 1e-9)
        );
        assert!(a.windows(2).all(|w| w[0].0 <= w[1].0));
        let b = d.series(1);
        assert!(b.iter().all(|p| p.1.is_finite() && p.1 < 1.5));
        assert_eq!(d.time_range(), Some((0.0, (n - 1) as f64 * 1e-3)));
    }

    #[test]
    fn empty_and_all_nan() {
        let d = MinMaxDecimator::new(1, 10);
        assert_eq!(d.time_range(), None);
        assert!(d.series(0).is_empty());
        let mut d = MinMaxDecimator::new(1, 10);
        for i in 0..50 {
            d.push(i as f64, &[f64::NAN]);
        }
        assert!(d.series(0).is_empty());
        assert_eq!(d.time_range(), Some((0.0, 49.0)));
    }
}
