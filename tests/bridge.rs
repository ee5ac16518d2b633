//! `launcher run --plant bridge`: the hardware emulator and the bridge node in place of the
//! plant, over a real UDP link on loopback, in realtime mode. Each test has its own iceoryx2
//! prefix and its own ports, so they run in parallel with the others.

#![allow(clippy::unwrap_used)]

mod support;
use std::net::UdpSocket;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};
use support::bridge_kit::{final_errors, free_ports, launcher_in, node_pids, scenario, sim};
use support::{leftovers, prefix, remove_run, temp_dir};

/// One run of this file at a time: each is a set of real-time processes, and on two cores a
/// second set starting beside it (or the 60 s test's simulation) stalls its loops by several
/// periods, which the paper's arm gains do not survive. What these tests check is the bridge,
/// not how the stack shares a crowded machine.
fn machine() -> std::sync::MutexGuard<'static, ()> {
    static MACHINE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    MACHINE.lock().unwrap_or_else(|e| e.into_inner())
}

fn launcher(scenario: &Path, out: &Path, prefix: &str) -> std::process::Command {
    launcher_in("realtime", scenario, out, prefix)
}

#[test]
fn bridge_and_emulator_run_the_paper_scenario_on_its_events_and_garbage_never_gets_in() {
    let _machine = machine();
    let out = temp_dir("run");
    let ports = free_ports();
    let sc = scenario(3.0, &out, ports, "");
    let p = prefix("br");
    // Garbage at the bridge's port all through the run, from a stranger's socket.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = stop.clone();
    let noise = std::thread::spawn(move || {
        let s = UdpSocket::bind("127.0.0.1:0").unwrap();
        let mut sent = 0u64;
        while !flag.load(std::sync::atomic::Ordering::Relaxed) {
            let junk: Vec<u8> = (0..(sent % 400) as u8).collect();
            let _ = s.send_to(&junk, ("127.0.0.1", ports.0));
            sent += 1;
            std::thread::sleep(Duration::from_millis(5));
        }
    });
    // The arm and the observer woken by the bridge's event (`--trigger state`).
    let o = launcher(&sc, &out, &p)
        .args(["--trigger", "state"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    noise.join().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "launcher failed: {stderr}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_ne!(summary["verdict"], "diverged", "{summary:#}");
    assert!(summary["stopped"].is_null(), "{summary:#}");
    assert_eq!(summary["mode"], "realtime");
    let link = &summary["inputs"]["link"];
    assert!(link["accepted"].as_u64().unwrap() >= 2900, "{link}");
    assert!(link["wrong_source"].as_u64().unwrap() > 100, "{link}");
    assert!(summary["timing"]["emulator"]["cycles"].as_u64().unwrap() > 2900);
    // The run's end stopped the robot, which said so.
    let stop = &summary["inputs"]["stop"];
    assert_eq!(stop["reason"], "finished", "{stop}");
    assert_eq!(stop["acknowledged"], true, "{stop}");
    assert_eq!(summary["timing"]["emulator"]["stop"]["reason"], "finished");
    // Every command went through the URDF's joint limits.
    let limits = &summary["inputs"]["limits"];
    assert!(limits["commands"].as_u64().unwrap() > 2900, "{limits}");
    assert_eq!(limits["effort_nm"][6], 38.0, "{limits}");
    // Each state the bridge published woke the arm (with no event it would wait forever).
    let arm = &summary["timing"]["arm_ctrl"];
    let answered = arm["cycles"].as_u64().unwrap() - arm["deadline_misses"].as_u64().unwrap();
    assert!(answered > 2500, "{arm}");
    let rows = std::fs::read_to_string(out.join("recording.csv"))
        .unwrap()
        .lines()
        .count();
    assert!(rows > 2900, "{rows} rows");
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(node_pids("_node", &p).is_empty());
    remove_run(&out);
}

#[test]
fn a_silent_hardware_stops_the_run_with_a_named_error() {
    let _machine = machine();
    let out = temp_dir("silent");
    let sc = scenario(20.0, &out, free_ports(), "hardware_timeout_s = 0.3");
    let p = prefix("bs");
    let mut child = launcher(&sc, &out, &p)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Freeze the robot once the run is under way: alive to the launcher, silent on the wire.
    let t0 = Instant::now();
    let emulator = loop {
        assert!(t0.elapsed() < Duration::from_secs(20), "no emulator");
        if !node_pids("bridge_node", &p).is_empty()
            && let Some(&pid) = node_pids("emulator_node", &p).first()
        {
            break pid;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    std::thread::sleep(Duration::from_millis(800));
    // SAFETY: kill(2) on a process of our own run.
    unsafe { libc::kill(emulator, libc::SIGSTOP) };
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "the run did not stop"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
    assert!(!status.success());
    assert!(stderr.contains("sent no valid state"), "{stderr}");
    assert!(out.join("summary.json").exists(), "the recording is kept");
    // The bridge tried to stop the frozen robot; nothing could answer.
    let stop = &support::summary(&out)["inputs"]["stop"];
    assert_eq!(stop["reason"], "failed", "{stop}");
    assert_eq!(stop["acknowledged"], false, "{stop}");
    assert_eq!(stop["packets_sent"], 20, "{stop}");
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(node_pids("_node", &p).is_empty());
    remove_run(&out);
}

#[test]
fn lockstep_through_the_wire_records_exactly_what_the_simulation_records() {
    let _machine = machine();
    let (sim_out, run_out) = (temp_dir("lsim"), temp_dir("lrun"));
    let sc = scenario(2.0, &run_out, free_ports(), "");
    let p = prefix("bl");
    sim(&sc, &sim_out);
    let r = launcher_in("lockstep", &sc, &run_out, &p).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let a = std::fs::read_to_string(sim_out.join("recording.csv")).unwrap();
    let b = std::fs::read_to_string(run_out.join("recording.csv")).unwrap();
    // The bridge sees the robot only through its messages: the true port work, which only a
    // plant that integrates the robot knows, is NaN there ("not measured"); all else is equal.
    let (a, a_true) = without_true_work(&a);
    let (b, b_true) = without_true_work(&b);
    assert_eq!(a.len(), b.len());
    assert!(
        a == b,
        "the recording through the wire differs from the simulation's"
    );
    assert!(a_true.iter().all(|v| v.is_finite()) && !a_true.is_empty());
    assert!(b_true.iter().all(|v| v.is_nan()) && b_true.len() == a_true.len());
    // The bridge is named as itself in the timing report, not as the plant.
    let summary = support::summary(&run_out);
    assert!(
        summary["timing"]["bridge"]["cycles"].is_u64(),
        "{summary:#}"
    );
    assert!(summary["timing"]["plant"].is_null(), "{summary:#}");
    let stop = &support::summary(&run_out)["inputs"]["stop"];
    assert_eq!(stop["reason"], "finished", "{stop}");
    assert_eq!(stop["acknowledged"], true, "{stop}");
    // `last_tick` is the newest state the bridge had accepted, the run's last (tick 1999 of
    // 2000) or, resent, the one the robot stepped to under the last command; the robot
    // acknowledges from where it stopped (the contract, section 9).
    let (last, ack) = (stop["last_tick"].as_u64(), stop["ack_tick"].as_u64());
    let robot = summary["timing"]["emulator"]["stop"]["tick"].as_u64();
    assert_eq!(ack, robot, "{stop} {summary:#}");
    let (last, ack) = (last.unwrap(), ack.unwrap());
    assert!(
        (1999..=2000).contains(&last) && (last..=last + 1).contains(&ack),
        "{stop}"
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(node_pids("_node", &p).is_empty());
    let _ = std::fs::remove_dir_all(&sim_out);
    let _ = std::fs::remove_dir_all(&run_out);
}

#[test]
fn a_frozen_bridge_puts_the_robot_into_its_safe_state_until_commands_resume() {
    let _machine = machine();
    let out = temp_dir("frozen");
    let sc = scenario(3.0, &out, free_ports(), "command_timeout_periods = 20");
    let p = prefix("bf");
    let child = launcher(&sc, &out, &p)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let bridge = loop {
        assert!(t0.elapsed() < Duration::from_secs(20), "no bridge");
        if let Some(&pid) = node_pids("bridge_node", &p).first() {
            break pid;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    std::thread::sleep(Duration::from_millis(700));
    // SAFETY: kill(2) on a process of our own run.
    unsafe { libc::kill(bridge, libc::SIGSTOP) };
    std::thread::sleep(Duration::from_millis(300));
    // SAFETY: as above.
    unsafe { libc::kill(bridge, libc::SIGCONT) };
    let o = child.wait_with_output().unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // Frozen while the controllers were answering it, the bridge saw no command for longer
    // than the stale limit: its input watchdog latched the safe state, so the run is `failed`
    // (README, "Verdict"), exit 1. (Frozen before they answered, on a slow start, nothing is
    // latched and the run finishes: exit 0.)
    let latched = !summary["inputs"]["safe_state"]
        .as_array()
        .unwrap()
        .is_empty();
    let stderr = String::from_utf8_lossy(&o.stderr);
    if latched {
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert_eq!(summary["verdict"], "failed", "{summary:#}");
        assert_eq!(summary["failure"]["reason"], "stale", "{summary:#}");
    } else {
        assert!(o.status.success(), "{stderr}");
        assert!(summary["failure"].is_null(), "{summary:#}");
    }
    let emu = &summary["timing"]["emulator"];
    assert!(emu["watchdog_trips"].as_u64().unwrap() >= 1, "{summary:#}");
    // 300 ms frozen, less the 20 periods of the timeout: about 280 periods of safe state.
    let safe = emu["safe_state_periods"].as_u64().unwrap();
    assert!(
        (150..=600).contains(&safe),
        "{safe} periods in the safe state"
    );
    assert!(stderr.contains("safe state"), "{stderr}");
    assert!(
        stderr.contains("commands received: following them"),
        "{stderr}"
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
}

/// A 60 s real-time acceptance run, as `bridge_phase.rs`'s are: not in the suite's time, run by
/// `.ci/run` with the other `#[ignore]`d tests (`cargo test --all-features -- --ignored`).
#[test]
#[ignore = "a 60 s real-time acceptance run; .ci/run runs it (cargo test --all-features -- --ignored)"]
fn a_5_ms_link_with_prediction_ends_where_the_simulation_ends_and_raw_measurements_end_cleanly() {
    let _machine = machine();
    // The issue's acceptance: the paper scenario, all 60 s, in real time, 5 ms added each way
    // (a 10 ms round trip). Only the final errors compare: on the way, the base controller's
    // free-running 2 Hz phase against the robot's start moves the runs apart by up to 10 % of
    // the initial error, with or without delay.
    let (sim_out, out, raw_out) = (temp_dir("dsim"), temp_dir("dpred"), temp_dir("draw"));
    let sc = scenario(60.0, &out, free_ports(), "link_delay_s = 0.005");
    sim(&sc, &sim_out);
    let sim = support::summary(&sim_out);
    assert_eq!(sim["verdict"], "converged");

    let p = prefix("bd");
    let o = launcher(&sc, &out, &p).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = support::summary(&out);
    assert!(run["stopped"].is_null(), "{run:#}");
    assert_eq!(run["verdict"], "converged", "{run:#}");
    let pred = &run["inputs"]["prediction"];
    // The round trip is 10 periods; the model is the robot's own, so each prediction matches
    // the measurement of its tick far below anything the controllers notice.
    assert!(pred["predicted"].as_u64().unwrap() > 55_000, "{pred}");
    assert!(
        pred["horizon_max_periods"].as_u64().unwrap() >= 10,
        "{pred}"
    );
    let mean = pred["horizon_mean_periods"].as_f64().unwrap();
    assert!((9.5..10.5).contains(&mean), "{pred}");
    // Most predictions match their measurement to rounding (the model is the robot's own). The
    // largest single error is a property of the host as much: when the emulator is descheduled
    // it pauses its clock, the robot applies a command one period other than predicted, and
    // for a few periods the prediction is off (README, "Known limitations"; 1.5e-3 rad seen in
    // CI, 1.8e-6 on a quiet host). What must hold on any host: off checks are rare, and the
    // error over the whole run is far below what the controllers notice.
    let checked = pred["checked"].as_u64().unwrap();
    let off = pred["off_checks"].as_u64().unwrap();
    assert!(checked > 50_000 && off * 20 <= checked, "{pred}");
    assert!(
        pred["joint_error_rms_rad"].as_f64().unwrap() < 1e-4,
        "{pred}"
    );
    let initial = sim["ee_error"]["initial_pos"].as_f64().unwrap();
    for (a, b) in final_errors(&sim).iter().zip(final_errors(&run)) {
        assert!(
            (a - b).abs() <= 0.01 * initial,
            "sim {a} vs bridge {b}: {run:#}"
        );
    }
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));

    // The same link with the controllers seeing raw measurements, 3 s.
    let raw = scenario(
        3.0,
        &raw_out,
        free_ports(),
        "link_delay_s = 0.005\nprediction = \"off\"",
    );
    let p = prefix("bo");
    let o = launcher(&raw, &raw_out, &p).output().unwrap();
    let run = support::summary(&raw_out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // With the critically damped arm (31 ms of linearised delay margin) the raw 10 ms round
    // trip no longer diverges within a fraction of a second as it did with the paper's
    // overdamped gains; what it does over a whole run is not characterised yet (issue 13), so
    // only its clean end is checked here: a finished run's verdict, nothing left behind.
    assert!(
        ["converged", "bounded", "growing", "diverged"]
            .contains(&run["verdict"].as_str().unwrap_or("")),
        "{run:#}"
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(node_pids("_node", &p).is_empty());
    for d in [sim_out, out, raw_out] {
        let _ = std::fs::remove_dir_all(&d);
    }
}

/// The CSV text without its `e_true_*` columns, and the values of those columns.
fn without_true_work(csv: &str) -> (String, Vec<f64>) {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let keep: Vec<bool> = header.iter().map(|h| !h.starts_with("e_true_")).collect();
    let mut text = String::new();
    let mut values = Vec::new();
    for line in std::iter::once(header.join(",")).chain(lines.map(str::to_string)) {
        let fields: Vec<&str> = line.split(',').collect();
        let kept: Vec<&str> = fields
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(f, _)| *f)
            .collect();
        values.extend(
            fields
                .iter()
                .zip(&keep)
                .filter(|(_, k)| !**k)
                .filter_map(|(f, _)| f.parse::<f64>().ok()),
        );
        text.push_str(&kept.join(","));
        text.push('\n');
    }
    (text, values)
}
