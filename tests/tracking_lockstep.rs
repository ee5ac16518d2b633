//! The tracking scenarios in lock-step (four processes over iceoryx2) record what `launcher
//! sim` records, byte for byte: every node evaluates the references itself from the scenario,
//! at the state's time, so no message carries them and nothing can drift (README, "Tracking").
//! Cut to a few seconds (`--duration`) to stay short; the approach's end effector and the
//! slew's base (with the PC) are both moving by then.
#![allow(clippy::unwrap_used)]

mod support;
use support::*;

fn lockstep_matches_sim(scenario: &str, tag: &str) {
    let _machine = beside_others();
    let (sim_out, run_out, p) = (
        temp_dir(&format!("{tag}-sim")),
        temp_dir(&format!("{tag}-lock")),
        prefix(tag),
    );
    let s = launcher()
        .args(["sim", scenario, "--no-figures", "--duration", "3", "--out"])
        .arg(&sim_out)
        .output()
        .expect("sim");
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    let mut c = launcher();
    run_args(&mut c, scenario, "lockstep", &run_out, &p);
    let r = c.args(["--duration", "3"]).output().expect("run");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let a = std::fs::read(sim_out.join("recording.csv")).expect("sim csv");
    let b = std::fs::read(run_out.join("recording.csv")).expect("run csv");
    assert!(a.len() > 100_000, "{} bytes", a.len());
    assert!(
        a == b,
        "{scenario}: the lock-step recording differs from sim's"
    );
    let (sa, sb) = (summary(&sim_out), summary(&run_out));
    assert_eq!(sa["tracking"], sb["tracking"]);
    assert!(
        sa["tracking"]["ee"]["rms_pos_m"].is_f64(),
        "{}",
        sa["tracking"]
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(live_nodes(&p).is_empty());
    let _ = std::fs::remove_dir_all(&sim_out);
    let _ = std::fs::remove_dir_all(&run_out);
}

#[test]
fn tracking_approach_lockstep_is_sim() {
    lockstep_matches_sim("scenarios/tracking_approach.toml", "tra");
}

#[test]
fn tracking_slew_with_the_pc_lockstep_is_sim() {
    lockstep_matches_sim("scenarios/tracking_slew_passivity.toml", "trs");
}
