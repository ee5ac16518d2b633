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
    final_errors, free_port_pairs, free_ports, launcher_in, node_pids, scenario_at, sim,
    start_emulator, stop_emulator,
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

/// How often a case the host froze past the watchdog's limit is run again.
const RERUNS: usize = 2;

/// The watchdog's limit for the 1 kHz inputs in the scenario (`[watchdog] stale_periods`, in
/// ms at `T_m` = 1 ms).
const STALE_MS: f64 = 80.0;

/// One case of [`CASES`].
#[derive(Clone, Copy)]
struct Case {
    i: usize,
    phase: f64,
    drift: f64,
    report_first: bool,
}

impl std::fmt::Display for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "phase {}, drift {} ppm, report first {}",
            self.phase, self.drift, self.report_first
        )
    }
}

/// How a run of a case ended.
enum Outcome {
    Passed,
    /// The watchdog latched and the launcher's bare baseline loop, at the arm's priority on
    /// the arm's CPU, was itself frozen past the watchdog's limit in the same run (its wake
    /// max, ms): the host stopped every loop, not the stack. Run again.
    HostFroze(f64),
    Failed(Vec<String>),
}

// Six 60 s real-time runs, three side by side: about 2.5 minutes of real time, too long for
// the suite README's `cargo test` runs (under 10 minutes on 2 cores); `.ci/run` runs it as a
// step of its own with the other acceptance runs, from the suite's build: `cargo test
// --all-features -- --ignored`.
#[test]
#[ignore = "six 60 s real-time runs (2 min); .ci/run runs it (cargo test --all-features -- --ignored)"]
fn the_bridge_converges_against_a_robot_at_any_phase_and_with_drift() {
    let root = temp_dir("phase");
    std::fs::create_dir_all(&root).unwrap();
    let sim_sc = scenario_at(&root.join("sim.toml"), 60.0, free_ports(), "", |t| t);
    let sim_out = root.join("sim");
    sim(&sim_sc, &sim_out);
    let reference = support::summary(&sim_out);
    assert_eq!(reference["verdict"], "converged");

    let batch = std::env::var("SATBOT_PHASE_BATCH")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .unwrap_or(BATCH)
        .max(1);
    let mut todo: Vec<Case> = CASES
        .iter()
        .enumerate()
        .map(|(i, &(phase, drift, report_first))| Case {
            i,
            phase,
            drift,
            report_first,
        })
        .collect();
    let mut failures = Vec::new();
    let mut freezes = Vec::new();
    for attempt in 0..=RERUNS {
        let mut again = Vec::new();
        for cases in todo.chunks(batch) {
            let ports = free_port_pairs(cases.len());
            let runs: Vec<_> = cases
                .iter()
                .zip(ports)
                .map(|(&c, ports)| start_case(c, attempt, ports, &root))
                .collect();
            for (c, run) in runs {
                match finish_case(c, run, &reference) {
                    Outcome::Passed => {}
                    Outcome::HostFroze(ms) => {
                        eprintln!("{c}: the host froze every loop for {ms:.0} ms; run again");
                        freezes.push(format!("{c}: host froze {ms:.0} ms (attempt {attempt})"));
                        again.push(c);
                    }
                    Outcome::Failed(f) => failures.extend(f),
                }
            }
        }
        todo = again;
        if todo.is_empty() {
            break;
        }
    }
    for c in &todo {
        failures.push(format!(
            "{c}: the host froze past the watchdog in all {} runs",
            RERUNS + 1
        ));
    }
    eprintln!("host freezes that made a case run again: {freezes:#?}");
    assert!(failures.is_empty(), "{failures:#?}");
    let _ = std::fs::remove_dir_all(&root);
}

/// A started case: the hand-started emulator, the launcher run, their prefix and output.
struct Run {
    p: String,
    out: std::path::PathBuf,
    robot: support::bridge_kit::Emulator,
    run: std::process::Child,
}

fn start_case(c: Case, attempt: usize, ports: (u16, u16), root: &std::path::Path) -> (Case, Run) {
    let name = format!("c{}a{attempt}", c.i);
    let sc = scenario_at(&root.join(format!("{name}.toml")), 60.0, ports, "", |t| t);
    let p = prefix(&format!("ph{}{attempt}", c.i));
    let extra: &[&str] = if c.report_first {
        &["--report-first"]
    } else {
        &[]
    };
    let robot = start_emulator(&sc, &p, c.phase, c.drift, extra);
    let out = root.join(name);
    let run = launcher_in("realtime", &sc, &out, &p)
        .args(["--robot", &format!("127.0.0.1:{}", ports.1)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    (c, Run { p, out, robot, run })
}

fn finish_case(c: Case, r: Run, reference: &serde_json::Value) -> Outcome {
    let o = r.run.wait_with_output().unwrap();
    let (emu, emu_log) = stop_emulator(r.robot);
    let mut failures = Vec::new();
    if !leftovers(&r.p).is_empty() || !node_pids("_node", &r.p).is_empty() {
        failures.push(format!("{c}: processes or files left"));
    }
    let Some(s) = std::fs::read_to_string(r.out.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
    else {
        failures.push(format!(
            "{c}: launcher failed without a summary: {}\n{emu_log}",
            String::from_utf8_lossy(&o.stderr)
        ));
        return Outcome::Failed(failures);
    };
    let frozen_ms = s["timing"]["baseline"]["wake_latency"]["max_us"]
        .as_f64()
        .map(|us| us / 1e3);
    let safe = &s["inputs"]["safe_state"];
    let latched = safe.is_object()
        || safe.as_array().is_some_and(|a| !a.is_empty())
        || s["failure"]["reason"]
            .as_str()
            .is_some_and(|r| r.contains("stale"))
        || String::from_utf8_lossy(&o.stderr).contains("stale at t =");
    if let (false, true, Some(ms)) = (o.status.success(), latched, frozen_ms)
        && ms >= STALE_MS
        && failures.is_empty()
    {
        return Outcome::HostFroze(ms);
    }
    if !o.status.success() {
        failures.push(format!(
            "{c}: launcher failed (baseline wake max {frozen_ms:?} ms): {}\n{emu_log}",
            String::from_utf8_lossy(&o.stderr)
        ));
        return Outcome::Failed(failures);
    }
    let ph = &s["inputs"]["robot_phase"];
    eprintln!(
        "{c}: verdict {}, final errors {:?} (sim {:?}), prediction {}, robot phase {ph}, stop {}, baseline wake max {frozen_ms:?} ms",
        s["verdict"],
        final_errors(&s),
        final_errors(reference),
        s["inputs"]["prediction"],
        s["inputs"]["stop"]
    );
    if s["verdict"] != "converged" {
        failures.push(format!("{c}: verdict {}", s["verdict"]));
    }
    let initial = reference["ee_error"]["initial_pos"].as_f64().unwrap();
    for (a, b) in final_errors(reference).iter().zip(final_errors(&s)) {
        if (a - b).abs() > 0.01 * initial {
            failures.push(format!("{c}: final error {b} against sim's {a}"));
        }
    }
    // The robot ran where it was told: its states arrived in the tenth of the period its
    // phase names (a hop on loopback and a wake-up later), or, drifting, all over the period.
    let tenths: Vec<u64> = (0..10)
        .map(|t| ph["arrival_tenths"][t].as_u64().unwrap())
        .collect();
    let total: u64 = tenths.iter().sum();
    if c.drift == 0.0 {
        // The tenth of the phase and the next two: the bridge stamps an arrival when it wakes,
        // and its wake-up p99 under two CPU hogs is 0.2-0.34 ms (README's tables). A robot at
        // another phase puts below 1 % there.
        let t = (c.phase * 10.0) as usize;
        let at = tenths[t] + tenths[(t + 1) % 10] + tenths[(t + 2) % 10];
        if (at as f64) < 0.9 * total as f64 {
            failures.push(format!("{c}: arrivals by tenth {tenths:?}"));
        }
    } else if tenths.iter().any(|&n| (n as f64) < 0.01 * total as f64) {
        // 50 ppm over 60 s is 3 ms: three sweeps of the period, about 10 % per tenth (3.2-16 %
        // seen in four runs; the bridge moves its send point as the robot passes it), where a
        // robot at a fixed phase leaves 7 or 8 of the 10 tenths at 0.0-0.5 %. 1 % lies
        // between the two.
        failures.push(format!("{c}: drift did not sweep the period: {tenths:?}"));
    }
    if s["inputs"]["stop"]["acknowledged"] != true || emu["stop"]["reason"] != "finished" {
        failures.push(format!(
            "{c}: stop {} / {}",
            s["inputs"]["stop"], emu["stop"]
        ));
    }
    if failures.is_empty() {
        let _ = std::fs::remove_dir_all(&r.out);
        Outcome::Passed
    } else {
        Outcome::Failed(failures)
    }
}
