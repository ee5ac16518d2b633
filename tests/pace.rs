//! `--pace 1.0`: a lock-step run takes at least its simulated time in wall time (each period
//! waits for its absolute deadline), says so in `summary.json`, and records what an unpaced
//! `launcher sim` records, byte for byte. Only the lower bound is asserted: a loaded host can
//! make a paced run later, never earlier.
#![allow(clippy::unwrap_used)]

mod support;
use support::*;

#[test]
fn a_paced_lockstep_run_keeps_to_wall_time_and_records_what_sim_records() {
    let _machine = beside_others();
    let (sim_out, run_out, p) = (temp_dir("pace-sim"), temp_dir("pace-run"), prefix("pc"));
    let d = "1.5";
    let r = launcher()
        .args([
            "sim",
            "scenarios/paper_passivity.toml",
            "--duration",
            d,
            "--no-figures",
        ])
        .arg("--out")
        .arg(&sim_out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let r = launcher()
        .args([
            "run",
            "scenarios/paper_passivity.toml",
            "--mode",
            "lockstep",
        ])
        .args([
            "--duration",
            d,
            "--pace",
            "1.0",
            "--no-figures",
            "--prefix",
            &p,
        ])
        .arg("--out")
        .arg(&run_out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s = summary(&run_out);
    assert_eq!(s["pace"]["factor"], 1.0);
    assert_eq!(s["pace"]["periods"], 1500);
    assert_eq!(
        s["invocation"]["overrides"]["pace"], 1.0,
        "{}",
        s["invocation"]
    );
    // The last period waited for t = 1.499 s of wall time after the loop started.
    assert!(s["wall_s"].as_f64().unwrap() >= 1.499, "{}", s["wall_s"]);
    assert!(summary(&sim_out)["pace"].is_null());
    let a = std::fs::read(sim_out.join("recording.mcap")).unwrap();
    let b = std::fs::read(run_out.join("recording.mcap")).unwrap();
    assert!(a == b, "pacing changed the recording");
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    let _ = std::fs::remove_dir_all(&sim_out);
    let _ = std::fs::remove_dir_all(&run_out);
}

#[test]
fn pace_is_refused_where_it_does_not_apply() {
    for args in [
        vec![
            "run",
            "scenarios/paper_passivity.toml",
            "--mode",
            "realtime",
            "--pace",
            "1.0",
        ],
        vec!["run", "scenarios/paper_passivity.toml", "--pace", "0"],
        vec!["sim", "scenarios/paper_passivity.toml", "--pace=-1"],
        vec!["sim", "scenarios/paper_passivity.toml", "--live", "nowhere"],
    ] {
        let r = launcher().args(&args).output().unwrap();
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(
            err.contains("--pace") || err.contains("--live"),
            "{args:?}: {err}"
        );
    }
}
