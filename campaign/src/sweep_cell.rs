//! One cell of a sweep's map (a stability map over `T_b` and a second parameter): the scenario
//! with `T_b` and the y parameter set and the passivity controller as the map asks, simulated
//! on virtual time in this process and judged.

use crate::CampaignError;
use report::{SweepCell, Verdict};
use scenario::{ScenarioFile, Setup};
use std::path::Path;

/// The second axis of the map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum YAxis {
    /// Scale factor on the base damping gains `base.kd`.
    KdScale,
    /// Delay of the base command on its way to the plant (ms), `channels.base_to_plant.delay_s`.
    BaseDelay,
}

/// How a cell runs the passivity controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PcVariant {
    Off,
    /// As the scenario configures it.
    On,
    /// The spring energy budget with the exact observer.
    Budget,
}

/// The scenario of one cell: `T_b = x`, the y parameter, the PC on or off.
pub fn cell_file(base: &ScenarioFile, axis: YAxis, x: f64, y: f64, pc: PcVariant) -> ScenarioFile {
    let mut f = base.clone();
    f.t_b_s = x;
    f.passivity.enabled = pc != PcVariant::Off;
    if pc == PcVariant::Budget {
        f.passivity.budget = passivity::Budget::Spring;
        f.passivity.sampling = passivity::EnergySampling::Exact;
        f.passivity.deficit = passivity::Deficit::Threshold;
        f.passivity.e0 = [0.0; 6];
    }
    match axis {
        YAxis::KdScale => f.base.kd.iter_mut().for_each(|k| *k *= y),
        YAxis::BaseDelay => f.channels.base_to_plant.delay_s = y * 1e-3,
    }
    f
}

/// The worst of the four errors (base and end effector, position and rotation), each over its
/// floored initial value; `None` if any is not measured.
fn worst_ratio(
    s: &sim::Summary,
    rule: &scenario::VerdictRule,
    pick: impl Fn(&sim::ErrorSummary) -> [Option<f64>; 2],
) -> Option<f64> {
    let mut w: Option<f64> = None;
    for e in [&s.base_error, &s.ee_error] {
        let floors = [
            e.initial_pos.max(rule.floor_pos_m),
            e.initial_rot.max(rule.floor_rot_rad),
        ];
        for (v, i) in pick(e).into_iter().zip(floors) {
            let v = v? / i;
            w = Some(w.map_or(v, |w| if v.is_nan() || v > w { v } else { w }));
        }
    }
    w
}

/// One cell: run the scenario with `T_b = x` and the y parameter, judge it.
pub fn cell(
    base: &ScenarioFile,
    path: &Path,
    axis: YAxis,
    (x, y): (f64, f64),
    pc: PcVariant,
) -> Result<SweepCell, CampaignError> {
    let setup = Setup::new(cell_file(base, axis, x, y, pc), path)
        .map_err(|e| CampaignError::Cell(Box::new(e)))?;
    let s = sim::summarize(&setup);
    let rule = setup.verdict();
    Ok(SweepCell {
        x,
        y,
        verdict: Some(match s.verdict {
            sim::Verdict::Converged => Verdict::Converged,
            sim::Verdict::Bounded => Verdict::Bounded,
            sim::Verdict::Growing => Verdict::Growing,
            sim::Verdict::TooShort => Verdict::TooShort,
            sim::Verdict::Diverged => Verdict::Diverged,
            // A cell runs to its end on virtual time in this process (an interrupted sweep
            // lets the cells in flight finish); a latched input would be a failed cell, which
            // the map has no colour for: said, not drawn as something else.
            other => {
                return Err(CampaignError::Verdict(format!(
                    "sweep cell T_b = {x} s, y = {y}: verdict {other:?}"
                )));
            }
        }),
        settled_error_ratio: worst_ratio(&s, rule, |e| [e.settled_pos, e.settled_rot]),
        max_error_ratio: worst_ratio(&s, rule, |e| [Some(e.max_pos), Some(e.max_rot)]),
    })
}
