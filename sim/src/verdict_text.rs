//! One line that says how a run ended, from its `summary.json`: printed at the end of `sim` and
//! `run`, and the heading of its figures.

use serde_json::Value;

/// E.g. `diverged (guard: plant joint or base angular rate at t = 23.4 s)`,
/// `interrupted by SIGINT at t = 9.5 s`, `failed: node arm_ctrl dead at t = 1.5 s`.
pub fn verdict_text(summary: &Value) -> String {
    let verdict = summary["verdict"].as_str().unwrap_or("unknown");
    let t = |v: &Value| {
        v.as_f64()
            .map(|t| format!(" at t = {t:.3} s"))
            .unwrap_or_default()
    };
    match verdict {
        "diverged" if summary["stopped"].is_object() => {
            let s = &summary["stopped"];
            format!(
                "diverged (guard: {} {}{})",
                s["node"].as_str().unwrap_or("?"),
                s["signal"].as_str().unwrap_or("?"),
                t(&s["t_s"])
            )
        }
        "interrupted" => {
            let i = &summary["interrupted"];
            format!(
                "interrupted by {}{}",
                i["signal"].as_str().unwrap_or("a signal"),
                t(&i["t_s"])
            )
        }
        "failed" => {
            let f = &summary["failure"];
            let status = f["status"]
                .as_str()
                .map(|s| format!(" ({s})"))
                .unwrap_or_default();
            let stall = f["plant_stall_ms"]
                .as_f64()
                .map(|ms| format!(", {}", crate::stall_words(ms)))
                .unwrap_or_default();
            format!(
                "failed: node {} {}{status}{}{stall}",
                f["node"].as_str().unwrap_or("?"),
                f["reason"].as_str().unwrap_or("?"),
                t(&f["t_s"])
            )
        }
        "growing" => match summary["growth"]["per_100s"].as_f64() {
            Some(g) => format!("growing (error envelope x{g:.3} per 100 s)"),
            None => "growing".to_string(),
        },
        "too_short" => {
            let run = summary["simulated_s"].as_f64();
            let window = summary["growth"]["window_s"].as_f64();
            match (run, window) {
                (Some(r), Some(w)) => format!(
                    "too short to judge (a {r:.3} s run, shorter than its {w} s settle window)"
                ),
                _ => "too short to judge".to_string(),
            }
        }
        v => v.to_string(),
    }
}

/// The heading of a run's figures: scenario name and verdict.
pub fn figure_title(summary: &Value) -> String {
    format!(
        "{}: {}",
        summary["scenario"].as_str().unwrap_or("run"),
        verdict_text(summary)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_verdict_reads_as_a_sentence() {
        let s = serde_json::json!({"scenario": "paper_multirate", "verdict": "diverged",
            "stopped": {"node": "plant", "signal": "joint or base angular rate", "t_s": 23.4}});
        assert_eq!(
            figure_title(&s),
            "paper_multirate: diverged (guard: plant joint or base angular rate at t = 23.400 s)"
        );
        let s = serde_json::json!({"verdict": "interrupted",
            "interrupted": {"signal": "SIGINT", "t_s": 9.5}});
        assert_eq!(verdict_text(&s), "interrupted by SIGINT at t = 9.500 s");
        let s = serde_json::json!({"verdict": "failed",
            "failure": {"node": "arm_ctrl", "reason": "exited", "status": "signal: 9 (SIGKILL)", "t_s": 1.5}});
        assert_eq!(
            verdict_text(&s),
            "failed: node arm_ctrl exited (signal: 9 (SIGKILL)) at t = 1.500 s"
        );
        let s = serde_json::json!({"verdict": "failed", "failure": {"node": "arm_ctrl",
            "reason": "stale", "status": null, "t_s": 7.4, "plant_stall_ms": 95.2}});
        assert_eq!(
            verdict_text(&s),
            "failed: node arm_ctrl stale at t = 7.400 s, while the plant itself stalled \
             (95 ms late, no state published): a host stall"
        );
        assert_eq!(
            verdict_text(&serde_json::json!({"verdict": "converged"})),
            "converged"
        );
        let s = serde_json::json!({"verdict": "growing", "growth": {"per_100s": 2.27}});
        assert_eq!(
            verdict_text(&s),
            "growing (error envelope x2.270 per 100 s)"
        );
        let s = serde_json::json!({"verdict": "too_short", "simulated_s": 1.0,
            "growth": {"per_100s": null, "window_s": 5.0}});
        assert_eq!(
            verdict_text(&s),
            "too short to judge (a 1.000 s run, shorter than its 5 s settle window)"
        );
    }
}
