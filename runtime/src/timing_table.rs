//! The nodes' timing table, printed on stderr at the end of `launcher run`: one row per loop
//! of the summary's `"timing"` entry (each node's `LoopStats` report, and the baseline's).

use serde_json::Value;

/// The timing table (stderr): one row per loop, microseconds, at most 100 columns. Only the
/// column groups that some loop measured are printed: in lock-step there are no deadlines, so
/// no wake-up latency and no misses, only cycles and compute time.
pub fn table(timing: &serde_json::Map<String, Value>) -> Vec<String> {
    const GROUPS: [(&str, &str); 3] = [
        ("wake_latency", "wake"),
        ("compute", "compute"),
        ("state_to_torque_latency", "state->torque"),
    ];
    let has = |key: &str| timing.values().any(|v| v[key]["p50_us"].is_f64());
    let groups: Vec<(&str, &str)> = GROUPS.into_iter().filter(|(k, _)| has(k)).collect();
    if timing.is_empty() {
        return Vec::new();
    }
    let deadlines = has("wake_latency");
    let mut head = format!("{:<10} {:>8}", "loop", "cycles");
    let mut sub = format!("{:<10} {:>8}", "", "");
    if deadlines {
        head.push_str(&format!(" {:>7}", "misses"));
        sub.push_str(&format!(" {:>7}", ""));
    }
    for (_, title) in &groups {
        head.push_str(&format!(" | {:<20}", format!("{title} (us)")));
        sub.push_str(&format!(" | {:>6} {:>6} {:>6}", "p50", "p99", "max"));
    }
    let mut lines = vec![head.trim_end().to_string(), sub.trim_end().to_string()];
    let num = |v: &Value| {
        v.as_f64()
            .map(|x| {
                if x >= 999_999.5 {
                    format!("{x:>6.0e}")
                } else {
                    format!("{x:>6.0}")
                }
            })
            .unwrap_or_else(|| format!("{:>6}", "-"))
    };
    for (name, v) in timing {
        let mut row = format!("{name:<10} {:>8}", v["cycles"].as_u64().unwrap_or(0));
        if deadlines {
            row.push_str(&format!(
                " {:>7}",
                v["deadline_misses"].as_u64().unwrap_or(0)
            ));
        }
        for (key, _) in &groups {
            row.push_str(&format!(
                " | {} {} {}",
                num(&v[*key]["p50_us"]),
                num(&v[*key]["p99_us"]),
                num(&v[*key]["max_us"])
            ));
        }
        lines.push(row);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn stats(wake: bool, s2t: bool) -> Value {
        let h = json!({"p50_us": 33.2, "p99_us": 104.0, "p999_us": 900.0, "max_us": 9576.4});
        json!({
            "cycles": 60000, "deadline_misses": 12,
            "wake_latency": if wake { h.clone() } else { Value::Null },
            "compute": h,
            "state_to_torque_latency": if s2t { json!({"p50_us": 186.0, "p99_us": 560.0, "max_us": 123456.0}) } else { Value::Null },
        })
    }

    #[test]
    fn the_timing_table_fits_100_columns_and_shows_only_what_was_measured() {
        let mut rt = serde_json::Map::new();
        for (n, s2t) in [
            ("plant", true),
            ("arm_ctrl", false),
            ("passivity", false),
            ("baseline", false),
        ] {
            rt.insert(n.into(), stats(true, s2t));
        }
        let lines = table(&rt);
        assert_eq!(lines.len(), 6);
        assert!(lines.iter().all(|l| l.chars().count() <= 100), "{lines:#?}");
        assert!(lines[0].contains("misses") && lines[0].contains("state->torque"));
        // Lock-step: no deadlines, so neither wake-up latency nor misses.
        let mut ls = serde_json::Map::new();
        ls.insert("plant".into(), stats(false, false));
        ls.insert("arm_ctrl".into(), stats(false, false));
        let lines = table(&ls);
        assert!(
            !lines[0].contains("wake") && !lines[0].contains("misses"),
            "{lines:#?}"
        );
        assert!(!lines[0].contains("state->torque"));
        let plant = lines
            .iter()
            .find(|l| l.starts_with("plant"))
            .expect("plant row");
        assert!(!plant.contains(" - "), "{lines:#?}");
    }
}
