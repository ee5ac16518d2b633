//! The run's `summary.json`: the plant's own (it finishes its files on SIGTERM too), completed
//! with what only the launcher knows (how the supervision ended, the timing, the scheduling,
//! the invocation); or, where the plant wrote none (killed, or never started), one written
//! from what is known, with its unknown figures `null`.

use super::RunOptions;
use super::processes;
use super::supervisor::Supervised;
use runtime::node::Mode;
use runtime::rt_sched::{self, Permission};
use scenario::Setup;
use serde_json::{Value, json};
use std::path::Path;

/// The plant's summary at `path`, and `true`; or the stand-in for one it did not write, and
/// `false`.
pub(super) fn read_or_stand_in(path: &Path, setup: &Setup) -> (Value, bool) {
    let written = std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .filter(Value::is_object);
    let plant_wrote = written.is_some();
    let summary = written.unwrap_or_else(|| {
        json!({
            "scenario": setup.name(),
            "verdict": "failed",
            "stopped": null,
            "interrupted": null,
            "failure": null,
            "simulated_s": null,
            "ticks": null,
        })
    });
    (summary, plant_wrote)
}

/// A node that could not start: on the record at `path` (best effort: the error that follows
/// is what counts).
/// The plant side's own account of what failed (the bridge refusing the robot's start pose, or
/// a robot silent at the start: it writes the run's files with the stop it sent) is kept.
pub(super) fn record_start_failure(summary: &mut Value, path: &Path, e: &anyhow::Error) {
    summary["verdict"] = json!("failed");
    if !summary["failure"].is_object() {
        // Refused by the robot or the link: theirs, in their words; else the launcher's.
        let (node, reason) = match e.downcast_ref::<super::supervisor::StartRefused>() {
            Some(r) => (r.who.clone(), r.reason.clone()),
            None => ("launcher".to_string(), format!("{e:#}")),
        };
        summary["failure"] = json!({
            "node": node, "reason": reason, "t_s": null, "status": null,
            "plant_stall_ms": null,
        });
    }
    if let Some(dir) = path.parent() {
        sim::summary_room::give_back(dir);
    }
    let _ = serde_json::to_string_pretty(&summary).map(|j| std::fs::write(path, j));
}

/// How the supervision ended, on the record.
pub(super) fn record_outcome(
    summary: &mut Value,
    supervised: &Supervised,
    plant_wrote: bool,
    signal: Option<i32>,
    setup: &Setup,
    nodes: &[processes::Running],
) {
    match supervised {
        Supervised::Died {
            name,
            label,
            status,
            wall_s,
        } => record_death(summary, (name, label), status, *wall_s, setup.t_m_s()),
        Supervised::Interrupted => {
            if !plant_wrote {
                summary["verdict"] = json!("interrupted");
                summary["interrupted"] = json!({ "signal": null, "ticks": 0, "t_s": 0.0 });
            }
            // The plant saw the launcher's SIGTERM; the run was stopped by the user's signal.
            if summary["verdict"] == "interrupted"
                && let Some(sig) = signal
            {
                summary["interrupted"]["signal"] = json!(sim::signal_name(sig));
            }
        }
        Supervised::Finished => {
            if !plant_wrote {
                summary["failure"] = json!({
                    "node": processes::label_of(nodes, "plant"), "reason": "wrote no summary", "t_s": null, "status": null,
                    "plant_stall_ms": null,
                });
            }
        }
    }
}

/// A node that died: the failure, with the simulated time the plant replaced its input (its
/// record), or the plant side's own account of what failed completed with the exit status.
fn record_death(
    summary: &mut Value,
    (name, label): (&str, &str),
    status: &str,
    wall_s: f64,
    t_m_s: f64,
) {
    let input = match name {
        "arm_ctrl" => Some("arm"),
        "base_ctrl" => Some("base"),
        "passivity" => Some("passivity"),
        _ => None,
    };
    let t_s = input.and_then(|i| {
        summary["inputs"]["safe_state"]
            .as_array()?
            .iter()
            .find(|e| e["input"] == i)?["t_s"]
            .as_f64()
    });
    let own = name == "plant" && summary["failure"].is_object();
    if own {
        // The plant side said what failed (e.g. the hardware went silent).
        summary["failure"]["status"] = json!(status);
    } else {
        summary["failure"] = json!({
            "node": label,
            "reason": "exited",
            "status": status,
            "t_s": t_s,
            "plant_stall_ms": null,
            "wall_s": wall_s,
            // Where the plant had got to by its last progress report (every 1000
            // periods): a lower bound of the simulated time when no input records it.
            "last_reported_t_s": processes::last_reported_period() as f64 * t_m_s,
        });
    }
    summary["verdict"] = json!("failed");
}

/// The plant wrote no summary: said (once, with how to repair the recording) and marked.
pub(super) fn mark_unfinished(summary: &mut Value, out: &Path) {
    tracing::warn!(
        node = "launcher",
        "{}: the plant wrote no summary; recording.csv may end in a partial line and \
         recording.mcap has no summary section (`mcap recover` repairs it)",
        out.display()
    );
    summary["recording_unfinished"] = json!(true);
}

/// What only the launcher knows: the mode, the timing, the scheduling and the invocation.
pub(super) fn complete(
    summary: &mut Value,
    o: &RunOptions,
    timing: &serde_json::Map<String, Value>,
    perm: Option<&Permission>,
) {
    if let Some(obj) = summary.as_object_mut() {
        obj.insert("mode".into(), json!(format!("{:?}", o.mode).to_lowercase()));
        obj.insert("timing".into(), Value::Object(timing.clone()));
        obj.insert(
            "scheduling".into(),
            rt_sched::report(o.mode == Mode::Realtime, o.rt, o.placement, perm),
        );
        // The plant's `live` entry (with `--live`); not live otherwise, or if it wrote none.
        obj.entry("live").or_insert(Value::Null);
        obj.insert(
            "invocation".into(),
            crate::provenance::invocation(o.scenario, invocation_flags(o)),
        );
    }
}

/// The flags of the run, as the summary's `invocation` records them.
fn invocation_flags(o: &RunOptions) -> Value {
    json!({
        "mode": format!("{:?}", o.mode).to_lowercase(),
        "plant": format!("{:?}", o.plant).to_lowercase(),
        "trigger": format!("{:?}", o.trigger).to_lowercase(),
        "impair": o.overrides.impair,
        "duration_s": o.overrides.duration_s,
        "link_delay_ms": o.link_delay_ms,
        "cpu": o.cpu,
        "prefix": o.prefix,
        "out": o.out.map(|p| p.display().to_string()),
        "force": o.force,
        "pace": o.pace,
        "live": o.live.map(|a| a.to_string()),
        "live_wait_s": o.live_wait,
    })
}
