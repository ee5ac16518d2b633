//! The nodes' timing: the `timing {json}` line each node prints as it exits, gathered into the
//! summary's `"timing"` entry (its table is `runtime::timing_table`).

use super::processes::{self, Running};
use super::supervisor::Lines;
use serde_json::Value;
use std::sync::mpsc;

/// The timing reports the nodes printed as they exited, keyed by their label, and the
/// baseline's.
pub(super) fn collect(
    rx: &mpsc::Receiver<Lines>,
    nodes: &[Running],
    baseline: Option<Value>,
) -> serde_json::Map<String, Value> {
    let mut timing = serde_json::Map::new();
    while let Ok((name, line)) = rx.try_recv() {
        if let Some(j) = line.strip_prefix("timing ")
            && let Ok(v) = serde_json::from_str::<Value>(j)
        {
            timing.insert(processes::label_of(nodes, name), v);
        }
    }
    if let Some(b) = baseline {
        timing.insert("baseline".to_string(), b);
    }
    // A base controller on another host sent its report through the gateway: its row.
    if let Some(remote) = timing
        .get_mut("base_link")
        .and_then(|g| g.as_object_mut())
        .and_then(|g| g.remove("remote_node"))
        .filter(Value::is_object)
    {
        timing.insert("base_ctrl".to_string(), remote);
    }
    timing
}
