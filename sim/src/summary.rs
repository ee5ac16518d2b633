//! `summary.json`: the verdict and the figures of merit of a run.

use crate::{GuardTrip, PoseErrors, Tick};
use scenario::VerdictRule;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Converged,
    Bounded,
    Diverged,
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
    /// Largest error over the settle window at the end of the run (what the verdict judges).
    pub settled_pos: f64,
    pub settled_rot: f64,
}

impl ErrorSummary {
    fn add(&mut self, e: &PoseErrors, first: bool, settling: bool) {
        let (p, r) = (e.pos.norm(), e.angle);
        if first {
            self.initial_pos = p;
            self.initial_rot = r;
        }
        if settling {
            self.settled_pos = self.settled_pos.max(p);
            self.settled_rot = self.settled_rot.max(r);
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
    pub simulated_s: f64,
    pub ticks: u64,
    pub base_error: ErrorSummary,
    pub ee_error: ErrorSummary,
    pub energy: EnergySummary,
    pub pc: PcSummary,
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
    /// Start of the settle window (s).
    settle_from_s: f64,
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
}

impl SummaryBuilder {
    /// For a run of `duration_s` judged over its last `settle_window_s`.
    pub fn new(duration_s: f64, settle_window_s: f64) -> Self {
        Self {
            settle_from_s: duration_s - settle_window_s,
            ..Self::default()
        }
    }

    pub fn add(&mut self, t: &Tick) {
        let first = self.n == 0;
        let settling = t.state.t_s >= self.settle_from_s;
        self.base.add(&t.base_err, first, settling);
        self.ee.add(&t.ee_err, first, settling);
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
        self.n += 1;
    }

    /// The verdict rule (README, "Verdict"): diverged if the guard stopped the run or any error
    /// grew past `diverged_ratio` times its initial value (floored); converged if every error,
    /// at every period of the settle window, is at most `converged_ratio` times its initial
    /// value (floored); else bounded.
    pub fn finish(
        &self,
        scenario: &str,
        rule: &VerdictRule,
        stopped: Option<GuardTrip>,
        wall_s: f64,
    ) -> Summary {
        let ratios = |e: &ErrorSummary| {
            let ip = e.initial_pos.max(rule.floor_pos_m);
            let ir = e.initial_rot.max(rule.floor_rot_rad);
            (
                (e.max_pos / ip).max(e.max_rot / ir),
                (e.settled_pos / ip).max(e.settled_rot / ir),
            )
        };
        let (bmax, bfin) = ratios(&self.base);
        let (emax, efin) = ratios(&self.ee);
        let verdict = if stopped.is_some()
            || bmax.max(emax) > rule.diverged_ratio
            || !(bfin.max(efin)).is_finite()
        {
            Verdict::Diverged
        } else if bfin.max(efin) <= rule.converged_ratio {
            Verdict::Converged
        } else {
            Verdict::Bounded
        };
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
            stopped,
            simulated_s: self.t_last,
            ticks: self.n,
            base_error: self.base,
            ee_error: self.ee,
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
            wall_s,
        }
    }
}
