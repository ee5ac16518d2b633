//! Dead nodes in a real-time run: each node in turn is killed with SIGKILL. The launcher sees
//! the death at once (pidfd), tells the plant, which puts that node's input into the safe state;
//! the launcher then stops the rest, names the node and exits non-zero, and nothing of the run
//! is left. The runs are one after the other in one test: the 10 ms bound is on wall time and
//! parallel runs on two cores would measure each other.
#![allow(clippy::unwrap_used)]

mod support;
use std::process::Stdio;
use std::time::Duration;
use support::*;

/// Safe state within this long of the kill (issue 5), measured from the recording's stamp.
const BOUND_NS: u64 = 10_000_000;

#[test]
fn killing_any_node_puts_the_plant_in_its_safe_state_and_fails_the_run_cleanly() {
    let dir = temp_dir("wd");
    std::fs::create_dir_all(&dir).unwrap();
    // Staleness far out of reach, so that what is measured is the dead-node path alone (a
    // loaded 2-core machine can hold a loop back for tens of ms, which the stale watchdog
    // would rightly catch first).
    let scenario = edited_scenario("paper_passivity_printed", &dir.join("s.toml"), |t| {
        t.replace("duration_s = 60.0", "duration_s = 20.0")
            .replace("\nstale_periods = 80", "\nstale_periods = 2000")
    });
    let mut report = Vec::new();
    for (bin, node, input) in [
        ("arm_node", "arm_ctrl", Some("arm")),
        ("base_node", "base_ctrl", Some("base")),
        ("passivity_node", "passivity", Some("passivity")),
        ("plant_node", "plant", None),
    ] {
        let out = dir.join(node);
        let p = prefix(&format!("wd{}", &node[..2]));
        let mut c = launcher();
        run_args(&mut c, &scenario.to_string_lossy(), "realtime", &out, &p);
        let child = c
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        assert!(
            wait_for(|| live_nodes(&p).len() == 4, Duration::from_secs(20)),
            "nodes did not start"
        );
        std::thread::sleep(Duration::from_millis(1500));
        let pid = node_pid(&p, bin).unwrap();
        let killed_ns = now_ns();
        kill_pid(pid, 9);
        let r = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(
            r.status.code(),
            Some(1),
            "{node}: the run must fail: {stderr}"
        );
        assert!(
            stderr.contains(&format!("node {node} exited")),
            "{node}: {stderr}"
        );
        assert!(
            wait_for(|| live_nodes(&p).is_empty(), Duration::from_secs(2)),
            "{node}: orphans {:?}",
            live_nodes(&p)
        );
        assert!(leftovers(&p).is_empty(), "{node}: {:?}", leftovers(&p));
        // This run's folder says `failed` and names this node (a killed plant wrote no
        // summary: the launcher writes one).
        let s = summary(&out);
        assert_eq!(s["verdict"], "failed", "{node}: {s}");
        assert_eq!(s["failure"]["node"], node, "{s}");
        assert!(s["base_error"]["settled_pos"].is_null(), "{node}: {s}");
        if input.is_none() {
            assert_eq!(s["recording_unfinished"], true, "{node}: {s}");
        }
        if let Some(input) = input {
            let events = s["inputs"]["safe_state"].as_array().unwrap();
            let e = events
                .iter()
                .find(|e| e["input"] == input)
                .unwrap_or_else(|| panic!("{node}: no safe state for {input}: {events:?}"));
            assert_eq!(e["reason"], "dead", "{node}: {e}");
            let stamp = e["stamp_ns"].as_u64().unwrap();
            assert!(
                stamp >= killed_ns,
                "{node}: safe state before the kill: {e}"
            );
            let after = stamp - killed_ns;
            report.push(format!(
                "{node}: safe state ({}) {:.2} ms after SIGKILL",
                e["reason"],
                after as f64 * 1e-6
            ));
            assert!(
                after <= BOUND_NS,
                "{node}: safe state {after} ns after the kill"
            );
            // The recording goes on in the safe state until the run is stopped.
            let mask = |row: &str| row.rsplit(',').next().unwrap().parse::<u32>().unwrap();
            let csv = std::fs::read_to_string(out.join("recording.csv")).unwrap();
            assert!(csv.lines().skip(1).any(|l| mask(l) != 0));
        }
        // The next run on the same prefix starts cleanly.
        let next = run_to_end(
            &short_scenario("paper_continuous", 0.5, &dir.join(format!("next_{node}"))),
            "lockstep",
            &dir.join(format!("next_out_{node}")),
            &p,
            &[],
        );
        assert!(
            next.status.success(),
            "{node}: next run: {}",
            String::from_utf8_lossy(&next.stderr)
        );
        assert!(leftovers(&p).is_empty());
    }
    for line in &report {
        eprintln!("{line}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
