//! The Zenoh link's rows under the timing table (with `--host`: the gateway's report is
//! `base_link`, the remote node's `base_ctrl`): per topic and direction the
//! frames that crossed, the latency from the sender's stamp to receipt (µs; `-` where the ends
//! do not share a clock), and per direction the frames lost, dropped unread and the reconnects.

use serde_json::Value;

fn num(v: &Value) -> String {
    v.as_f64()
        .map_or_else(|| format!("{:>7}", "-"), |x| format!("{x:>7.0}"))
}

/// One direction: the receiving end's `link` report.
fn direction(lines: &mut Vec<String>, to: &str, link: &Value) {
    for t in link["latency"].as_array().into_iter().flatten() {
        lines.push(format!(
            "{:<20} {:<7} {:>8} | {} {} {}",
            t["topic"].as_str().unwrap_or("?"),
            to,
            t["frames"].as_u64().unwrap_or(0),
            num(&t["p50_us"]),
            num(&t["p99_us"]),
            num(&t["max_us"])
        ));
    }
    let dropped: u64 = [
        "dropped_garbage",
        "dropped_version",
        "dropped_unknown",
        "dropped_size",
    ]
    .iter()
    .filter_map(|k| link[*k].as_u64())
    .sum();
    lines.push(format!(
        "  to {to}: {} lost, {dropped} dropped unread, {} reconnects, clock {}",
        link["lost"].as_u64().unwrap_or(0),
        link["reconnects"].as_u64().unwrap_or(0),
        if link["shared_clock"] == true {
            "shared"
        } else {
            "not shared (no latency)"
        }
    ));
}

/// The rows, or none when no node ran across the link.
pub fn rows(timing: &serde_json::Map<String, Value>) -> Vec<String> {
    let Some(gw) = timing.get("base_link") else {
        return Vec::new();
    };
    let mut lines = vec![
        format!(
            "{:<20} {:<7} {:>8} | {:<23}",
            "link topic", "to", "frames", "latency (us)"
        ),
        format!(
            "{:<20} {:<7} {:>8} | {:>7} {:>7} {:>7}",
            "", "", "", "p50", "p99", "max"
        ),
    ];
    direction(&mut lines, "host", &gw["link"]);
    let remote = timing.get("base_ctrl").map_or(&Value::Null, |r| &r["link"]);
    if remote.is_object() {
        direction(&mut lines, "remote", remote);
    } else {
        lines.push("  to remote: no report from the remote node".into());
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn both_directions_with_latency_only_where_measured() {
        let link = |shared: bool, topic: &str| {
            json!({"lost": 2, "reconnects": 1, "dropped_garbage": 1, "dropped_size": 1,
                   "shared_clock": shared,
                   "latency": [{"topic": topic, "frames": 120,
                                "p50_us": if shared { json!(80.0) } else { Value::Null },
                                "p99_us": if shared { json!(300.0) } else { Value::Null },
                                "max_us": if shared { json!(900.0) } else { Value::Null }}]})
        };
        let mut t = serde_json::Map::new();
        t.insert("plant".into(), json!({"cycles": 1}));
        t.insert(
            "base_link".into(),
            json!({"link": link(true, "base_ctrl/command")}),
        );
        t.insert(
            "base_ctrl".into(),
            json!({"link": link(false, "plant/state")}),
        );
        let r = rows(&t);
        assert_eq!(r.len(), 6, "{r:#?}");
        assert!(
            r[2].contains("base_ctrl/command") && r[2].contains("300"),
            "{r:#?}"
        );
        assert!(
            r[3].contains("2 lost, 2 dropped unread, 1 reconnects"),
            "{r:#?}"
        );
        assert!(r[4].contains("plant/state") && r[4].contains('-'), "{r:#?}");
        assert!(r.iter().all(|l| l.chars().count() <= 100));
        t.remove("base_link");
        assert!(rows(&t).is_empty());
    }
}
