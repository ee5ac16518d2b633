//! One finished run of a campaign: what the results file holds per run.

use serde::{Deserialize, Serialize};

/// A run's row. Errors are norms (m for positions, rad for rotation angles); `null` when the
/// run did not measure them (a run stopped before its settle window) or they are not finite
/// (JSON has no infinity).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Row {
    pub run: u64,
    /// The drawn values, in the header's `columns` order.
    pub values: Vec<f64>,
    /// Draws refused before this one (an inertia no rigid body has).
    pub redraws: u32,
    /// `converged`, `bounded`, `diverged`, `failed`.
    pub verdict: String,
    pub base_settled_pos_m: Option<f64>,
    pub base_settled_rot_rad: Option<f64>,
    pub ee_settled_pos_m: Option<f64>,
    pub ee_settled_rot_rad: Option<f64>,
    pub base_peak_pos_m: Option<f64>,
    pub base_peak_rot_rad: Option<f64>,
    pub ee_peak_pos_m: Option<f64>,
    pub ee_peak_rot_rad: Option<f64>,
    /// The worst of the four settled errors over its floored initial value (the verdict's
    /// measure: converged at most `converged_ratio`); `null` if any is not measured.
    pub settled_ratio: Option<f64>,
    /// Largest PC force (N) and torque (N m) applied, periods the PC was active.
    pub pc_peak_force_n: Option<f64>,
    pub pc_peak_torque_nm: Option<f64>,
    pub pc_periods_active: u64,
    /// Lowest observed energy of any dof over the run (J).
    pub energy_min_j: Option<f64>,
    /// Simulated time covered (s).
    pub simulated_s: f64,
    /// Wall time of the run (s): the only field that differs between two runs of the same row.
    pub wall_s: f64,
}

fn fin(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The row of run `run` from its summary.
pub fn row_of(
    run: u64,
    values: Vec<f64>,
    redraws: u32,
    s: &sim::Summary,
    rule: &scenario::VerdictRule,
    wall_s: f64,
) -> Row {
    let verdict = serde_json::to_value(s.verdict)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{:?}", s.verdict).to_lowercase());
    let mut ratio = Some(0.0f64);
    for e in [&s.base_error, &s.ee_error] {
        for (v, i) in [
            (e.settled_pos, e.initial_pos.max(rule.floor_pos_m)),
            (e.settled_rot, e.initial_rot.max(rule.floor_rot_rad)),
        ] {
            ratio = match (ratio, v) {
                (Some(r), Some(v)) => Some(if (v / i).is_nan() {
                    f64::NAN
                } else {
                    r.max(v / i)
                }),
                _ => None,
            };
        }
    }
    Row {
        run,
        values,
        redraws,
        verdict,
        base_settled_pos_m: s.base_error.settled_pos.and_then(fin),
        base_settled_rot_rad: s.base_error.settled_rot.and_then(fin),
        ee_settled_pos_m: s.ee_error.settled_pos.and_then(fin),
        ee_settled_rot_rad: s.ee_error.settled_rot.and_then(fin),
        base_peak_pos_m: fin(s.base_error.max_pos),
        base_peak_rot_rad: fin(s.base_error.max_rot),
        ee_peak_pos_m: fin(s.ee_error.max_pos),
        ee_peak_rot_rad: fin(s.ee_error.max_rot),
        settled_ratio: ratio.filter(|r| r.is_finite()),
        pc_peak_force_n: fin(s.pc.peak_force),
        pc_peak_torque_nm: fin(s.pc.peak_torque),
        pc_periods_active: s.pc.periods_active,
        energy_min_j: fin(s
            .energy
            .min_per_dof
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)),
        simulated_s: s.simulated_s,
        wall_s,
    }
}

impl Row {
    /// Diverged or failed: what the report counts as not held.
    pub fn diverged(&self) -> bool {
        self.verdict == "diverged" || self.verdict == "failed"
    }

    /// The row without its wall time: what two runs of the same campaign share.
    pub fn without_wall(&self) -> Row {
        Row {
            wall_s: 0.0,
            ..self.clone()
        }
    }
}
