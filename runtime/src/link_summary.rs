//! The summary's `"link"` entry (with `--host`): which node ran across the Zenoh link, when
//! the link was lost (s after the gateway was ready, about the run's time), and what the run
//! did about it, from the gateway's `timing` report; `null` without a remote node.

use serde_json::{Value, json};

/// Sets `summary["link"]` from the timing reports.
pub fn record(summary: &mut Value, timing: &serde_json::Map<String, Value>) {
    let Some(gw) = timing.get("base_link") else {
        return;
    };
    let remote = timing.get("base_ctrl").map_or(&Value::Null, |r| &r["link"]);
    let losses = gw["link_losses_s"].clone();
    let lost = losses.as_array().is_some_and(|l| !l.is_empty());
    let outcome = match (
        lost,
        gw["link_stopped_run"].as_bool(),
        gw["link_resumed"].as_u64(),
    ) {
        (false, _, _) => Value::Null,
        (true, Some(true), _) => json!("stopped"),
        (true, _, Some(n)) if n > 0 => json!("resumed"),
        // Lost, and the run ended before the peer came back.
        (true, _, _) => json!("not back by the end"),
    };
    summary["link"] = json!({
        "node": schedule::NodeId::Base.name(),
        "on_link_loss": gw["on_link_loss"],
        "lost_at_s": losses,
        "outcome": outcome,
        "reconnects": gw["link"]["reconnects"],
        "lost_frames_to_host": gw["link"]["lost"],
        "lost_frames_to_remote": remote["lost"],
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_loss_is_named_with_its_outcome_and_a_clean_link_has_none() {
        let mut t = serde_json::Map::new();
        t.insert(
            "base_link".into(),
            json!({"link": {"reconnects": 1, "lost": 4}, "link_losses_s": [10.4],
                   "link_resumed": 1, "link_stopped_run": false, "on_link_loss": "resume"}),
        );
        let mut s = json!({});
        record(&mut s, &t);
        assert_eq!(s["link"]["node"], "base_ctrl");
        assert_eq!(s["link"]["outcome"], "resumed");
        assert_eq!(s["link"]["lost_at_s"][0], 10.4);
        assert!(s["link"]["lost_frames_to_remote"].is_null());
        t.insert(
            "base_link".into(),
            json!({"link": {}, "link_losses_s": [], "link_resumed": 0}),
        );
        record(&mut s, &t);
        assert!(s["link"]["outcome"].is_null());
        let mut none = json!({});
        record(&mut none, &serde_json::Map::new());
        assert!(none.get("link").is_none());
    }
}
