//! The few lines of a run's summary a person reads on a terminal (what `launcher sim` and `run`
//! print at their end there); the JSON stays in `summary.json` (180-300 lines on a terminal
//! would scroll the timing table away).

use serde_json::Value;

/// A number with its unit, or `n/a` where the summary has `null` (not measured).
fn num(v: &Value, unit: &str) -> String {
    v.as_f64()
        .map_or_else(|| "n/a".to_string(), |x| format!("{x:.3e} {unit}"))
}

/// One pose error's line: initial, final and settled (largest over the settle window).
fn error_line(label: &str, e: &Value) -> String {
    format!(
        "  {label:<10} position {} -> {} (settled {}), rotation {} -> {} (settled {})",
        num(&e["initial_pos"], "m"),
        num(&e["final_pos"], "m"),
        num(&e["settled_pos"], "m"),
        num(&e["initial_rot"], "rad"),
        num(&e["final_rot"], "rad"),
        num(&e["settled_rot"], "rad"),
    )
}

/// The short text: the simulated and wall time, the two pose errors, the PC's
/// activity, the tracking errors, and where the full summary is.
pub fn short_summary(summary: &Value, summary_path: &std::path::Path) -> Vec<String> {
    // The verdict is the launcher's last line, after this.
    let mut lines = vec![format!(
        "  simulated {} in {} of wall time ({} periods)",
        summary["simulated_s"]
            .as_f64()
            .map_or("n/a".into(), |s| format!("{s:.3} s")),
        summary["wall_s"]
            .as_f64()
            .map_or("n/a".into(), |s| format!("{s:.2} s")),
        summary["ticks"]
            .as_u64()
            .map_or("n/a".into(), |t| t.to_string()),
    )];
    lines.push(error_line("base", &summary["base_error"]));
    lines.push(error_line("end eff.", &summary["ee_error"]));
    let pc = &summary["pc"];
    lines.push(match pc["periods_active"].as_u64() {
        Some(0) => "  PC applied no wrench (off, or never needed)".to_string(),
        Some(n) => format!(
            "  PC acted in {n} periods, peak force {} (norm), peak torque {}",
            num(&pc["peak_force"], "N"),
            num(&pc["peak_torque"], "N m")
        ),
        None => "  PC: n/a".to_string(),
    });
    let t = &summary["tracking"];
    if t.is_object() {
        lines.push(format!(
            "  tracking from {} s: end eff. rms {} / {}, base rms {} / {}",
            t["from_s"].as_f64().unwrap_or(f64::NAN),
            num(&t["ee"]["rms_pos_m"], "m"),
            num(&t["ee"]["rms_rot_rad"], "rad"),
            num(&t["base"]["rms_pos_m"], "m"),
            num(&t["base"]["rms_rot_rad"], "rad"),
        ));
    }
    lines.push(format!(
        "  the whole summary: {} (printed as JSON on stdout when it is not a terminal)",
        summary_path.display()
    ));
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_summary_is_a_few_lines_and_says_what_is_not_measured() {
        let s = serde_json::json!({
            "scenario": "paper_passivity", "verdict": "bounded", "simulated_s": 2.0,
            "wall_s": 0.5, "ticks": 2000,
            "base_error": {"initial_pos": 0.12, "final_pos": 0.014, "settled_pos": 0.12,
                "initial_rot": 0.12, "final_rot": 0.019, "settled_rot": null},
            "ee_error": {"initial_pos": 0.1, "final_pos": 1e-6, "settled_pos": 2e-6,
                "initial_rot": 0.1, "final_rot": 1e-6, "settled_rot": 2e-6},
            "pc": {"peak_force": 86.3, "peak_torque": 25.7, "periods_active": 685},
            "tracking": {"from_s": 1.0, "ee": {"rms_pos_m": 0.002, "rms_rot_rad": 0.004},
                "base": {"rms_pos_m": 0.02, "rms_rot_rad": 0.03}}
        });
        let lines = short_summary(&s, std::path::Path::new("out/x/summary.json"));
        assert!(lines.len() <= 8, "{lines:#?}");
        assert!(lines[0].contains("2.000 s") && lines[0].contains("2000 periods"));
        assert!(
            lines[1].contains("1.200e-1 m -> 1.400e-2 m"),
            "{}",
            lines[1]
        );
        assert!(lines[1].contains("(settled n/a)"), "{}", lines[1]);
        assert!(lines[3].contains("685 periods") && lines[3].contains("8.630e1 N"));
        assert!(
            lines
                .last()
                .is_some_and(|l| l.contains("out/x/summary.json"))
        );
    }
}
