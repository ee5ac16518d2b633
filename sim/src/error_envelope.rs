//! The trend of a run's error envelope: whether the error that keeps a run from converging is
//! growing (docs/verification.md, "Verdict").
//!
//! The envelope of each of the four error norms (base and end-effector position and rotation
//! angle) is its largest value in consecutive windows of `settle_window_s`, laid back from the
//! end of the run so that the last window is the settle window. Over the last half of the run
//! (at least [`MIN_WINDOWS`] whole windows), `ln(envelope)` is fitted by least squares against
//! the windows' mid times; `exp(100 s · slope)` is the norm's growth per 100 s. The first half
//! is left out: it holds the transient from the initial error, whose decay would hide a slow
//! growth behind it. The maximum, not an average, because a residual oscillation is what the
//! verdict judges (its largest excursion over the settle window).
//!
//! Nothing is stored per period: the fit's running sums per norm, updated as a window closes.

use serde::Serialize;

/// Fewer windows than this in the last half of the run: the trend is not judged.
pub const MIN_WINDOWS: u64 = 3;
/// A norm whose envelope grows by more than this factor per 100 s is growing. Well above what
/// a steady oscillation shows from window to window (its envelope wavers by a few per cent),
/// well below the 2x per 100 s of `paper_passivity_printed`.
pub const GROWING_PER_100S: f64 = 1.25;

/// A norm is judged when its settled error is above this fraction of the converged band
/// (`converged_ratio` of its initial value): below it (1e-4 of the initial error with the
/// default 1 % band) an envelope is at the dead zone's or the integrator's level, where its
/// trend says nothing about the loop. A growing norm under the band is still judged: the
/// rotation of `paper_passivity_printed` at 40 s is 0.9 % of its initial error, and growing.
pub const TREND_FLOOR: f64 = 0.01;

/// `summary.json`'s `growth`: the envelope's trend, as the verdict judged it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GrowthSummary {
    /// The largest growth per 100 s of the envelopes of the norms whose settled error is above
    /// [`TREND_FLOOR`] of the converged band; `null` when not judged (a converged, diverged,
    /// too short or unfinished run, or fewer than [`MIN_WINDOWS`] windows).
    pub per_100s: Option<f64>,
    /// The threshold above which the run is `growing`.
    pub growing_above_per_100s: f64,
    /// The envelope's window (the settle window, s), where the fit starts (s) and how many
    /// windows it has.
    pub window_s: f64,
    pub from_s: f64,
    pub windows: u64,
}

/// Least-squares sums of `ln(envelope)` against time, for one norm.
#[derive(Clone, Copy, Debug, Default)]
struct Fit {
    n: f64,
    st: f64,
    sy: f64,
    stt: f64,
    sty: f64,
    /// A window whose envelope was zero or not finite: no logarithm, no trend.
    broken: bool,
}

impl Fit {
    fn add(&mut self, t: f64, max: f64) {
        if !(max.is_finite() && max > 0.0) {
            self.broken = true;
            return;
        }
        let y = max.ln();
        self.n += 1.0;
        self.st += t;
        self.sy += y;
        self.stt += t * t;
        self.sty += t * y;
    }

    /// Growth factor per 100 s, if at least [`MIN_WINDOWS`] windows were fitted.
    fn per_100s(&self) -> Option<f64> {
        let denom = self.n * self.stt - self.st * self.st;
        if self.broken || self.n < MIN_WINDOWS as f64 || denom <= 0.0 {
            return None;
        }
        let slope = (self.n * self.sty - self.st * self.sy) / denom;
        Some((100.0 * slope).exp())
    }
}

/// The envelope of the four norms, window by window.
#[derive(Clone, Debug, Default)]
pub struct ErrorEnvelope {
    window_s: f64,
    from_s: f64,
    windows: u64,
    /// The window being filled and its maxima.
    current: Option<u64>,
    max: [f64; 4],
    fits: [Fit; 4],
}

impl ErrorEnvelope {
    /// For a run of `duration_s` judged over its last `window_s`.
    pub fn new(duration_s: f64, window_s: f64) -> Self {
        let windows = if window_s > 0.0 && duration_s.is_finite() {
            (0.5 * duration_s / window_s).floor().max(0.0) as u64
        } else {
            0
        };
        Self {
            window_s,
            from_s: duration_s - windows as f64 * window_s,
            windows,
            ..Self::default()
        }
    }

    /// One period's norms `[base pos, base rot, ee pos, ee rot]` at time `t_s`.
    pub fn add(&mut self, t_s: f64, norms: [f64; 4]) {
        if self.windows == 0 || t_s < self.from_s {
            return;
        }
        let k = (((t_s - self.from_s) / self.window_s).floor() as u64).min(self.windows - 1);
        if self.current != Some(k) {
            self.close();
            self.current = Some(k);
            self.max = norms;
        } else {
            for (m, x) in self.max.iter_mut().zip(norms) {
                *m = m.max(x);
            }
        }
    }

    fn close(&mut self) {
        if let Some(k) = self.current.take() {
            let mid = self.from_s + (k as f64 + 0.5) * self.window_s;
            for (f, &m) in self.fits.iter_mut().zip(&self.max) {
                f.add(mid, m);
            }
        }
    }

    /// The growth per 100 s of the largest-growing norm among `judged` (the norms above
    /// [`TREND_FLOOR`] of the converged band), if any was judged.
    pub fn growth(&self, judged: [bool; 4]) -> Option<f64> {
        let mut done = self.clone();
        done.close();
        done.fits
            .iter()
            .zip(judged)
            .filter(|(_, j)| *j)
            .map(|(f, _)| f.per_100s())
            .collect::<Option<Vec<f64>>>()
            .and_then(|g| g.into_iter().reduce(f64::max))
    }

    pub fn summary(&self, per_100s: Option<f64>) -> GrowthSummary {
        GrowthSummary {
            per_100s,
            growing_above_per_100s: GROWING_PER_100S,
            window_s: self.window_s,
            from_s: self.from_s,
            windows: self.windows,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1 Hz oscillation whose amplitude is `a(t)`, sampled at 1 kHz for `d` seconds.
    fn run(d: f64, a: impl Fn(f64) -> f64) -> ErrorEnvelope {
        let mut e = ErrorEnvelope::new(d, 5.0);
        for k in 0..(d * 1000.0) as u64 {
            let t = k as f64 * 1e-3;
            let x = a(t) * (std::f64::consts::TAU * t).sin().abs() + 1e-9;
            e.add(t, [x, x, 1e-3, 1e-3]);
        }
        e
    }

    #[test]
    fn a_doubling_every_100_s_reads_as_2() {
        let g = run(60.0, |t| 0.01 * 2f64.powf(t / 100.0))
            .growth([true, true, false, false])
            .unwrap();
        assert!((g - 2.0).abs() < 0.01, "{g}");
    }

    #[test]
    fn a_steady_or_decaying_oscillation_is_not_growing() {
        let steady = run(60.0, |_| 0.01).growth([true; 4]).unwrap();
        assert!((steady - 1.0).abs() < 1e-3, "{steady}");
        let decaying = run(60.0, |t| (-t / 20.0).exp())
            .growth([true, true, false, false])
            .unwrap();
        assert!(decaying < 0.01, "{decaying}");
    }

    #[test]
    fn only_the_judged_norms_count_and_short_runs_are_not_judged() {
        let e = run(60.0, |t| 0.01 * 3f64.powf(t / 100.0));
        let flat = e.growth([false, false, true, true]).unwrap();
        assert!((flat - 1.0).abs() < 1e-9, "{flat}");
        assert_eq!(e.growth([false; 4]), None);
        // 20 s: two windows in the last half, fewer than MIN_WINDOWS.
        assert_eq!(run(20.0, |_| 0.01).growth([true; 4]), None);
        assert_eq!(run(30.0, |_| 0.01).summary(None).windows, 3);
    }
}
