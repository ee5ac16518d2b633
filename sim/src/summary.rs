//! `summary.json`: the verdict and the figures of merit of a run.

use crate::error_envelope::{ErrorEnvelope, GROWING_PER_100S, GrowthSummary, TREND_FLOOR};
use crate::tracking_summary::{TRACKING_FROM_S, TrackingAcc, TrackingSummary};
use crate::{Failure, GuardTrip, Interruption, PoseErrors, RunEnd, Tick};
use scenario::VerdictRule;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Converged,
    Bounded,
    /// Not converged, and the envelope of an error that keeps it from converging grows by more
    /// than [`GROWING_PER_100S`] per 100 s (docs/verification.md, "Verdict").
    Growing,
    Diverged,
    /// The run is shorter than its settle window: nothing settled to judge.
    #[serde(rename = "too_short")]
    TooShort,
    /// A signal stopped the run before its last period (its settle window is not complete).
    Interrupted,
    /// A node died, or the plant latched an input into its safe state.
    Failed,
}

/// Norms of one pose error over a run: position (m) and rotation angle (rad).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ErrorSummary {
    pub initial_pos: f64,
    pub final_pos: f64,
    pub max_pos: f64,
    pub initial_rot: f64,
    pub final_rot: f64,
    pub max_rot: f64,
    /// Largest error over the settle window at the end of the run (what the verdict judges);
    /// `None` (JSON `null`) unless the recording covers the whole window: a run stopped by the
    /// guard, a signal or a failure before its last period did not measure it.
    pub settled_pos: Option<f64>,
    pub settled_rot: Option<f64>,
}

impl ErrorSummary {
    fn add(&mut self, e: &PoseErrors, first: bool, settling: bool) {
        let (p, r) = (e.pos.norm(), e.angle);
        if first {
            self.initial_pos = p;
            self.initial_rot = r;
        }
        if settling {
            self.settled_pos = Some(self.settled_pos.map_or(p, |s| s.max(p)));
            self.settled_rot = Some(self.settled_rot.map_or(r, |s| s.max(r)));
        }
        self.final_pos = p;
        self.final_rot = r;
        self.max_pos = self.max_pos.max(p);
        self.max_rot = self.max_rot.max(r);
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnergySummary {
    /// Lowest observed energy per dof `[x, y, z, rx, ry, rz]` (J).
    pub min_per_dof: [f64; 6],
    pub final_per_dof: [f64; 6],
    /// Least-squares slope of the summed observed energy over the run (J/s): negative means
    /// the port kept producing energy (Fig. 7).
    pub trend_j_per_s: f64,
    /// Lowest true energy absorbed through the base port per dof (J, the plant's RK4 integral
    /// of `−F'_b · ẋ_b`, the recording's `e_true_*`); `null` when not measured (bridge).
    pub true_min_per_dof: Option<[f64; 6]>,
    pub true_final_per_dof: Option<[f64; 6]>,
    /// Largest `|E_obs − E_true|` per dof over the run (J): how far the observer drifted from
    /// the port's true work; `null` when not measured.
    pub observer_gap_max_per_dof: Option<[f64; 6]>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PcSummary {
    /// Largest PC force (norm of the translation part, N) and torque (N m) applied.
    pub peak_force: f64,
    pub peak_torque: f64,
    /// Periods in which the PC applied a non-zero wrench.
    pub periods_active: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub verdict: Verdict,
    /// Why the run stopped early, if it did.
    pub stopped: Option<GuardTrip>,
    /// The signal that stopped the run before its last period, if one did.
    pub interrupted: Option<Interruption>,
    /// The node that died or the input latched into the safe state, if any.
    pub failure: Option<Failure>,
    /// Simulated time covered by the recording: the end of its last period (s).
    pub simulated_s: f64,
    pub ticks: u64,
    pub base_error: ErrorSummary,
    pub ee_error: ErrorSummary,
    pub energy: EnergySummary,
    pub pc: PcSummary,
    /// RMS and peak errors against the references after the first second (tracking case).
    pub tracking: TrackingSummary,
    /// The trend of the error envelope that the verdict judged (`growing`).
    pub growth: GrowthSummary,
    pub wall_s: f64,
}

/// The true-work figures of [`EnergySummary`], accumulated.
#[derive(Clone, Copy, Debug, Default)]
struct TrueEnergy {
    min: [f64; 6],
    last: [f64; 6],
    gap: [f64; 6],
}

/// Accumulates a run's figures period by period, without storing the periods.
#[derive(Clone, Debug, Default)]
pub struct SummaryBuilder {
    /// Start of the settle window (s), its length and the run's.
    settle_from_s: f64,
    settle_window_s: f64,
    duration_s: f64,
    envelope: ErrorEnvelope,
    /// The period `T_m` (s) and the periods of a whole run.
    t_m_s: f64,
    run_ticks: u64,
    /// Number of the last period added.
    last_tick: Option<u64>,
    n: u64,
    base: ErrorSummary,
    ee: ErrorSummary,
    e_min: [f64; 6],
    e_final: [f64; 6],
    /// True port energy: min, final, largest gap to `E_obs`; `None` once a period lacked it.
    e_true: Option<TrueEnergy>,
    // Running sums for the least-squares slope of E(t).
    st: f64,
    se: f64,
    stt: f64,
    ste: f64,
    peak_f: f64,
    peak_t: f64,
    active: u64,
    t_last: f64,
    track_ee: TrackingAcc,
    track_base: TrackingAcc,
}

impl SummaryBuilder {
    /// For a run of `duration_s` in periods of `t_m_s`, judged over its last
    /// `settle_window_s`.
    pub fn new(duration_s: f64, settle_window_s: f64, t_m_s: f64) -> Self {
        Self {
            settle_from_s: duration_s - settle_window_s,
            settle_window_s,
            duration_s,
            envelope: ErrorEnvelope::new(duration_s, settle_window_s),
            t_m_s,
            run_ticks: (duration_s / t_m_s).round() as u64,
            ..Self::default()
        }
    }

    /// For a run of `setup`.
    pub fn for_setup(setup: &scenario::Setup) -> Self {
        let f = setup.file();
        Self::new(f.duration_s, f.verdict.settle_window_s, f.t_m_s)
    }

    /// Simulated time covered so far: the end of the last period added (s).
    pub fn simulated_s(&self) -> f64 {
        if self.n > 0 {
            self.t_last + self.t_m_s
        } else {
            0.0
        }
    }

    /// Periods added so far.
    pub fn ticks(&self) -> u64 {
        self.n
    }

    /// Whether the periods added so far reach the run's last period (the settle window was
    /// measured). By the last period's number, not by a count: the hardware bridge records the
    /// states that arrived, and a lost one does not make a finished run unfinished.
    pub fn complete(&self) -> bool {
        self.last_tick.is_some_and(|k| k + 1 >= self.run_ticks)
    }

    pub fn add(&mut self, t: &Tick) {
        let first = self.n == 0;
        let settling = t.state.t_s >= self.settle_from_s;
        self.base.add(&t.base_err, first, settling);
        self.ee.add(&t.ee_err, first, settling);
        self.envelope.add(
            t.state.t_s,
            [
                t.base_err.pos.norm(),
                t.base_err.angle,
                t.ee_err.pos.norm(),
                t.ee_err.angle,
            ],
        );
        self.track_ee.add(t.state.t_s, &t.ee_err);
        self.track_base.add(t.state.t_s, &t.base_err);
        let e = &t.pc.e_obs;
        for (m, &x) in self.e_min.iter_mut().zip(e) {
            *m = if first { x } else { m.min(x) };
        }
        self.e_final = *e;
        self.e_true = match (t.e_true, first) {
            (Some(w), true) => Some(TrueEnergy {
                min: w,
                last: w,
                gap: std::array::from_fn(|i| (e[i] - w[i]).abs()),
            }),
            (Some(w), false) => self.e_true.map(|mut a| {
                for i in 0..6 {
                    a.min[i] = a.min[i].min(w[i]);
                    a.gap[i] = a.gap[i].max((e[i] - w[i]).abs());
                }
                a.last = w;
                a
            }),
            (None, _) => None,
        };
        let (time, total) = (t.state.t_s, e.iter().sum::<f64>());
        self.st += time;
        self.se += total;
        self.stt += time * time;
        self.ste += time * total;
        let pc = &t.pc_applied;
        let f = (pc[0] * pc[0] + pc[1] * pc[1] + pc[2] * pc[2]).sqrt();
        let tq = (pc[3] * pc[3] + pc[4] * pc[4] + pc[5] * pc[5]).sqrt();
        self.peak_f = self.peak_f.max(f);
        self.peak_t = self.peak_t.max(tq);
        if f > 0.0 || tq > 0.0 {
            self.active += 1;
        }
        self.t_last = time;
        self.last_tick = Some(t.state.tick);
        self.n += 1;
    }

    /// The verdict (README, "Verdict"): first how the run ended ([`RunEnd::verdict`]: failed,
    /// diverged by the guard, interrupted); then, for a run that reached its last period, the
    /// error rule: diverged if any error grew past `diverged_ratio` times its initial value
    /// (floored); too short if the run is shorter than its settle window (settled figures
    /// `null`); converged if every error, at every period of the settle window, is at most
    /// `converged_ratio` times its initial value (floored); growing if the envelope of an error
    /// above [`TREND_FLOOR`] of that band grows by more than [`GROWING_PER_100S`] per 100 s over the last half of
    /// the run ([`ErrorEnvelope`]); else bounded.
    pub fn finish(
        &self,
        scenario: &str,
        rule: &VerdictRule,
        end: impl Into<RunEnd>,
        wall_s: f64,
    ) -> Summary {
        let end: RunEnd = end.into();
        let complete = self.complete();
        let too_short = self.duration_s < self.settle_window_s;
        let (mut base, mut ee) = (self.base, self.ee);
        if !complete || too_short {
            for e in [&mut base, &mut ee] {
                e.settled_pos = None;
                e.settled_rot = None;
            }
        }
        let ratios = |e: &ErrorSummary| {
            let ip = e.initial_pos.max(rule.floor_pos_m);
            let ir = e.initial_rot.max(rule.floor_rot_rad);
            let settled = |s: Option<f64>, i: f64| s.map_or(f64::NAN, |s| s / i);
            (
                (e.max_pos / ip).max(e.max_rot / ir),
                settled(e.settled_pos, ip).max(settled(e.settled_rot, ir)),
            )
        };
        // Settled ratio of each norm, [base pos, base rot, ee pos, ee rot].
        let settled = |e: &ErrorSummary| {
            let r = |s: Option<f64>, i: f64| s.map_or(f64::NAN, |s| s / i);
            [
                r(e.settled_pos, e.initial_pos.max(rule.floor_pos_m)),
                r(e.settled_rot, e.initial_rot.max(rule.floor_rot_rad)),
            ]
        };
        let mut growth = None;
        let verdict = end.verdict(complete, || {
            let (bmax, bfin) = ratios(&base);
            let (emax, efin) = ratios(&ee);
            if bmax.max(emax) > rule.diverged_ratio {
                Verdict::Diverged
            } else if too_short {
                Verdict::TooShort
            } else if !(bfin.max(efin)).is_finite() {
                Verdict::Diverged
            } else if bfin.max(efin) <= rule.converged_ratio {
                Verdict::Converged
            } else {
                let [a, b] = settled(&base);
                let [c, d] = settled(&ee);
                growth = self
                    .envelope
                    .growth([a, b, c, d].map(|x| x > TREND_FLOOR * rule.converged_ratio));
                if growth.is_some_and(|g| g > GROWING_PER_100S) {
                    Verdict::Growing
                } else {
                    Verdict::Bounded
                }
            }
        });
        let n = self.n as f64;
        let denom = n * self.stt - self.st * self.st;
        let trend = if denom > 0.0 {
            (n * self.ste - self.st * self.se) / denom
        } else {
            0.0
        };
        Summary {
            scenario: scenario.to_string(),
            verdict,
            stopped: end.trip,
            interrupted: end.interrupted,
            failure: end.failure,
            simulated_s: self.simulated_s(),
            ticks: self.n,
            base_error: base,
            ee_error: ee,
            energy: EnergySummary {
                min_per_dof: self.e_min,
                final_per_dof: self.e_final,
                trend_j_per_s: trend,
                true_min_per_dof: self.e_true.map(|a| a.min),
                true_final_per_dof: self.e_true.map(|a| a.last),
                observer_gap_max_per_dof: self.e_true.map(|a| a.gap),
            },
            pc: PcSummary {
                peak_force: self.peak_f,
                peak_torque: self.peak_t,
                periods_active: self.active,
            },
            tracking: TrackingSummary {
                from_s: TRACKING_FROM_S,
                ee: self.track_ee.finish(),
                base: self.track_base.finish(),
            },
            growth: self.envelope.summary(growth),
            wall_s,
        }
    }
}
