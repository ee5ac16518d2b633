//! The end of a run through the bridge: its files (`summary.json` with the link's counters,
//! the predictor's figures, the limits, the robot's phase and the stop), the `timing` and
//! `done` lines, and the exit the ending calls for.

use crate::bridge_node::{Bridge, Ending, StopReport};
use anyhow::{Context, Result};
use runtime::node::Mode;
use transport::Transport;

impl<B: Transport> Bridge<'_, B> {
    /// Writes the run's files and the closing lines; the bridge's own failure is the result.
    pub(crate) fn finish(self, ending: Ending, stop: &StopReport, wall: f64) -> Result<()> {
        let (shell, setup, cfg) = (self.shell, self.setup, self.cfg);
        let lockstep = shell.args.mode == Mode::Lockstep;
        let mut rec = self.rec;
        if let Some(t) = &rec.trip {
            tracing::warn!("{t}; recording kept up to that point");
        }
        let inputs = self.inputs;
        inputs.log_safe_events();
        let k = rec.last.map_or(0, |r| r + 1);
        let link = serde_json::to_value(self.link.counts())?;
        let prediction = self.prediction.map(serde_json::to_value).transpose()?;
        let mut timing = self.stats.to_json();
        if let Some(obj) = timing.as_object_mut() {
            obj.insert("link".into(), link.clone());
            if let Some(p) = &prediction {
                obj.insert("prediction".into(), p.clone());
            }
            obj.insert("skipped_periods".into(), self.skipped_periods.into());
        }
        // How the run ended, by the same rule as the plant node's (`sim::RunEnd`).
        let end = sim::RunEnd {
            interrupted: shell.interruption(&rec.files),
            failure: inputs.robot.failure().or_else(|| match &ending {
                // The bridge's own failures are the robot's side: silent, refused at the
                // start, out of the predictor's range.
                Ending::Failed(e) => Some(sim::Failure {
                    node: "hardware".into(),
                    reason: e.to_string(),
                    t_s: Some(k as f64 * setup.t_m_s()),
                    status: None,
                    plant_stall_ms: None,
                }),
                _ => None,
            }),
            trip: rec.trip,
        };
        let mut report = inputs.robot.report();
        report["link"] = link.clone();
        if let Some(p) = prediction {
            report["prediction"] = p;
        }
        report["limits"] = serde_json::to_value(self.limits.counts())?;
        report["robot_phase"] = if lockstep {
            serde_json::Value::Null
        } else {
            serde_json::to_value(self.phase.stats())?
        };
        report["robot"] = cfg.hardware_addr.to_string().into();
        report["stop"] = serde_json::to_value(stop)?;
        let live = runtime::live::node_hook::finish_live(shell, &mut rec.files, rec.live.take())?;
        rec.files
            .finish(setup, end, wall, [("inputs", report), ("live", live)])
            .with_context(|| format!("{}: writing the run's files", shell.args.out.display()))?;
        tracing::info!(ticks = k, wall_s = wall, link = %link, "done");
        runtime::machine_line::emit(format_args!("timing {timing}"));
        runtime::machine_line::emit(format_args!("done {k}"));
        match ending {
            Ending::Failed(e) => Err(e),
            _ => Ok(()),
        }
    }
}
