//! Phase independence, the acceptance of the bridge against robots on clocks of their own: the
//! paper scenario, all 60 s in real time, against the emulator started by hand as an external
//! robot (`launcher run --plant bridge --robot`) at four phases of its cycle against the bus's
//! grid and with a clock 50 ppm fast (which sweeps the whole period three times in the run).
//! A sixth case plays a robot that reports first and acts after (`--report-first`, as a
//! physical robot whose state at a cycle is the end of the period before): one period more
//! between state and torque, which the bridge's roll-out absorbs when the robot fills its echo
//! stamps as the contract says. Every case must converge and end where `launcher sim` ends,
//! within 1 % of the initial error. The runs go side by side, [`BATCH`] at a time (all six at
//! once stalled this shared 2-core host by several periods per second: the arm, observer,
//! base controller, bridge and emulator of each run are five 1 kHz loops).

#![allow(clippy::unwrap_used)]

mod support;
use std::process::Stdio;
use support::bridge_kit::{
    final_errors, free_ports, launcher_in, node_pids, scenario_at, sim, start_emulator,
    stop_emulator,
};
use support::{leftovers, prefix, temp_dir};

/// Runs side by side (`SATBOT_PHASE_BATCH` overrides it).
const BATCH: usize = 3;

/// The cases: robot phase (fraction of `T_m`), drift (ppm), reporting first.
const CASES: [(f64, f64, bool); 6] = [
    (0.05, 0.0, false),
    (0.3, 0.0, false),
    (0.6, 0.0, false),
    (0.9, 0.0, false),
    (0.5, 50.0, false),
    (0.3, 0.0, true),
];

// Five 60 s real-time runs side by side: under the load of the rest of the suite on 2 cores
// the host's stalls latch the 80-period watchdog and the phase histogram smears, so this does
// not yet pass on a busy host (issue 13 stays open for it). Run it alone:
// `cargo test -p launcher --test bridge_phase -- --ignored --nocapture`.
#[test]
#[ignore = "five 60 s real-time runs; not yet reliable under load (issue 13)"]
fn the_bridge_converges_against_a_robot_at_any_phase_and_with_drift() {
    let root = temp_dir("phase");
    std::fs::create_dir_all(&root).unwrap();
    let sim_sc = scenario_at(&root.join("sim.toml"), 60.0, free_ports(), "", |t| t);
    let sim_out = root.join("sim");
    sim(&sim_sc, &sim_out);
    let reference = support::summary(&sim_out);
    assert_eq!(reference["verdict"], "converged");
    let initial = reference["ee_error"]["initial_pos"].as_f64().unwrap();

    let batch = std::env::var("SATBOT_PHASE_BATCH")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .unwrap_or(BATCH)
        .max(1);
    let mut failures = Vec::new();
    for (b, cases) in CASES.chunks(batch).enumerate() {
        let mut runs = Vec::new();
        for (j, &(phase, drift, report_first)) in cases.iter().enumerate() {
            let i = b * batch + j;
            let ports = free_ports();
            let sc = scenario_at(&root.join(format!("c{i}.toml")), 60.0, ports, "", |t| t);
            let p = prefix(&format!("ph{i}"));
            let extra: &[&str] = if report_first {
                &["--report-first"]
            } else {
                &[]
            };
            let robot = start_emulator(&sc, &p, phase, drift, extra);
            let out = root.join(format!("c{i}"));
            let run = launcher_in("realtime", &sc, &out, &p)
                .args(["--robot", &format!("127.0.0.1:{}", ports.1)])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            runs.push((
                format!("phase {phase}, drift {drift} ppm, report first {report_first}"),
                drift,
                phase,
                p,
                out,
                robot,
                run,
            ));
        }
        for (case, drift, phase, p, out, robot, run) in runs {
            let o = run.wait_with_output().unwrap();
            let (emu, emu_log) = stop_emulator(robot);
            if !o.status.success() {
                failures.push(format!(
                    "{case}: launcher failed: {}\n{emu_log}",
                    String::from_utf8_lossy(&o.stderr)
                ));
                continue;
            }
            let s = support::summary(&out);
            let ph = &s["inputs"]["robot_phase"];
            eprintln!(
                "{case}: verdict {}, final errors {:?} (sim {:?}), prediction {}, robot phase {ph}, stop {}",
                s["verdict"],
                final_errors(&s),
                final_errors(&reference),
                s["inputs"]["prediction"],
                s["inputs"]["stop"]
            );
            if s["verdict"] != "converged" {
                failures.push(format!("{case}: verdict {}", s["verdict"]));
            }
            for (a, b) in final_errors(&reference).iter().zip(final_errors(&s)) {
                if (a - b).abs() > 0.01 * initial {
                    failures.push(format!("{case}: final error {b} against sim's {a}"));
                }
            }
            // The robot ran where it was told: its states arrived in the tenth of the period its
            // phase names (a hop on loopback and a wake-up later), or, drifting, all over the period.
            let tenths: Vec<u64> = (0..10)
                .map(|t| ph["arrival_tenths"][t].as_u64().unwrap())
                .collect();
            let total: u64 = tenths.iter().sum();
            if drift == 0.0 {
                // The tenth of the phase and the next (a late wake-up of the bridge).
                let t = (phase * 10.0) as usize;
                let at = tenths[t] + tenths[(t + 1) % 10];
                if (at as f64) < 0.9 * total as f64 {
                    failures.push(format!("{case}: arrivals by tenth {tenths:?}"));
                }
            } else if tenths.iter().any(|&n| (n as f64) < 0.05 * total as f64) {
                failures.push(format!(
                    "{case}: drift did not sweep the period: {tenths:?}"
                ));
            }
            if s["inputs"]["stop"]["acknowledged"] != true || emu["stop"]["reason"] != "finished" {
                failures.push(format!(
                    "{case}: stop {} / {}",
                    s["inputs"]["stop"], emu["stop"]
                ));
            }
            if !leftovers(&p).is_empty() || !node_pids("_node", &p).is_empty() {
                failures.push(format!("{case}: processes or files left"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    let _ = std::fs::remove_dir_all(&root);
}
