//! The bridge's ends and guards, end to end against the emulator: a stop packet on every end
//! the bridge lives through (divergence guard, Ctrl-C, a controller's death; the run's end and
//! the bridge's own failure are in `bridge.rs`), the URDF's joint limits at the robot, the
//! start-state check, and an external robot named with `--robot`.

#![allow(clippy::unwrap_used)]

mod support;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};
use support::bridge_kit::{
    free_ports, launcher_in, node_pids, scenario, scenario_at, start_emulator, stop_emulator,
};
use support::{leftovers, prefix, remove_run, repo, temp_dir};

/// One run of this file at a time (see `bridge.rs`).
fn machine() -> std::sync::MutexGuard<'static, ()> {
    static MACHINE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    MACHINE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Waits until the run of `prefix` has its bridge up and `ms` more milliseconds passed.
fn wait_running(p: &str, ms: u64) {
    let t0 = Instant::now();
    while node_pids("bridge_node", p).is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(20), "no bridge");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(ms));
}

#[test]
fn a_guard_trip_stops_the_robot() {
    let _m = machine();
    let out = temp_dir("eguard");
    // A rate bound the arm's first motions exceed: the guard trips within the first second.
    let sc = scenario_at(&out.with_extension("toml"), 5.0, free_ports(), "", |t| {
        t.replace("guard_rate_radps = 100.0", "guard_rate_radps = 0.02")
    });
    let p = prefix("eg");
    let o = launcher_in("realtime", &sc, &out, &p).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = support::summary(&out);
    assert_eq!(s["verdict"], "diverged", "{s:#}");
    assert!(s["stopped"]["signal"].is_string(), "{s:#}");
    let stop = &s["inputs"]["stop"];
    assert_eq!(stop["reason"], "guard", "{stop}");
    assert_eq!(stop["acknowledged"], true, "{stop}");
    assert_eq!(s["timing"]["emulator"]["stop"]["reason"], "guard", "{s:#}");
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
}

#[test]
fn ctrl_c_stops_the_robot() {
    let _m = machine();
    let out = temp_dir("eint");
    let sc = scenario(20.0, &out, free_ports(), "");
    let p = prefix("ei");
    // Its own process group, as a terminal's foreground job: Ctrl-C reaches every process of
    // the run at once, the emulator too, which waits for the bridge's stop before it ends.
    let child = launcher_in("realtime", &sc, &out, &p)
        .process_group(0)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_running(&p, 1000);
    // SAFETY: kill(2) on the process group of our own child.
    unsafe { libc::kill(-(child.id() as i32), libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    let s = support::summary(&out);
    let stop = &s["inputs"]["stop"];
    assert_eq!(stop["reason"], "interrupted", "{stop}\n{stderr}");
    assert_eq!(stop["acknowledged"], true, "{stop}\n{stderr}");
    assert!(
        stderr.contains("stop received: safe state until restarted"),
        "{stderr}"
    );
    assert!(s["simulated_s"].as_f64().unwrap() < 10.0, "{s:#}");
    assert!(node_pids("_node", &p).is_empty());
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
}

#[test]
fn a_dead_controller_stops_the_robot() {
    let _m = machine();
    let out = temp_dir("edead");
    let sc = scenario(20.0, &out, free_ports(), "");
    let p = prefix("ed");
    let child = launcher_in("realtime", &sc, &out, &p)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_running(&p, 1000);
    let arm = *node_pids("arm_node", &p).first().unwrap();
    // SAFETY: kill(2) on a process of our own run.
    unsafe { libc::kill(arm, libc::SIGKILL) };
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{stderr}");
    assert!(stderr.contains("arm_ctrl"), "{stderr}");
    let s = support::summary(&out);
    let stop = &s["inputs"]["stop"];
    assert_eq!(stop["reason"], "controller_died", "{stop}\n{stderr}");
    assert_eq!(stop["acknowledged"], true, "{stop}\n{stderr}");
    assert_eq!(s["failure"]["node"], "arm_ctrl", "{s:#}");
    assert!(node_pids("_node", &p).is_empty());
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
}

#[test]
fn joint_torques_never_exceed_the_urdf_effort_limits_at_the_robot() {
    let _m = machine();
    let out = temp_dir("elim");
    std::fs::create_dir_all(&out).unwrap();
    // The paper robot with every joint rated for 5 N m: the paper's first torques (about 12 N m
    // at the shoulder) exceed it.
    let urdf = out.join("weak.urdf");
    let text = std::fs::read_to_string(repo().join("robots/satellite_lwr.urdf")).unwrap();
    let weak = regex_free_effort(&text, "5");
    assert_ne!(weak, text);
    std::fs::write(&urdf, weak).unwrap();
    let sc = scenario_at(&out.join("s.toml"), 1.0, free_ports(), "", |t| {
        t.replace(
            &format!("{}/robots/satellite_lwr.urdf", repo().display()),
            &urdf.display().to_string(),
        )
    });
    let p = prefix("el");
    let o = launcher_in("realtime", &sc, &out.join("run"), &p)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = support::summary(&out.join("run"));
    let limits = &s["inputs"]["limits"];
    assert_eq!(limits["effort_nm"][0], 5.0, "{limits}");
    let saturated: u64 = (0..7)
        .map(|j| limits["effort_saturated"][j].as_u64().unwrap())
        .sum();
    // The controllers asked for more than the rating (12 N m at the shoulder at the start)...
    assert!(saturated > 0, "{limits}");
    assert!(
        limits["max_requested_abs_tau_nm"][1].as_f64().unwrap() > 5.0,
        "{limits}"
    );
    // ...and what the robot applied never went beyond it.
    let applied = &s["timing"]["emulator"]["max_abs_tau_nm"];
    for j in 0..7 {
        let t = applied[j].as_f64().unwrap();
        assert!(t <= 5.0, "joint {} applied {t} N m: {applied}", j + 1);
    }
    assert!(applied[1].as_f64().unwrap() > 4.9, "{applied}");
    remove_run(&out);
}

/// Every `effort="..."` of a URDF set to `value`.
fn regex_free_effort(text: &str, value: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find("effort=\"") {
        out.push_str(&rest[..i + 8]);
        rest = &rest[i + 8..];
        let end = rest.find('"').unwrap();
        out.push_str(value);
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

#[test]
fn a_robot_named_with_robot_that_starts_off_the_scenario_is_refused_and_stopped() {
    let _m = machine();
    let out = temp_dir("estart");
    std::fs::create_dir_all(&out).unwrap();
    let (bridge_port, robot_port) = free_ports();
    let (_, unused) = free_ports();
    // The robot: the emulator started by hand on its own port, 0.3 rad off on joint 1.
    let robot_sc = scenario_at(
        &out.join("robot.toml"),
        20.0,
        (bridge_port, robot_port),
        "",
        |t| {
            t.replace(
                "q_rad = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]",
                "q_rad = [0.3, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]",
            )
        },
    );
    // The run's scenario names another robot address; `--robot` overrides it.
    let sc = scenario_at(
        &out.join("run.toml"),
        20.0,
        (bridge_port, unused),
        "",
        |t| t,
    );
    let p = prefix("es");
    let robot = start_emulator(&robot_sc, &p, 0.9, 0.0, &[]);
    let o = launcher_in("realtime", &sc, &out.join("run"), &p)
        .args(["--robot", &format!("127.0.0.1:{robot_port}")])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{stderr}");
    assert!(
        stderr.contains("does not start where the scenario's `[initial]` says"),
        "{stderr}"
    );
    assert!(
        stderr.contains("joint 1 (`lwr_a1`) q = 0.300000 rad, the scenario says 0.000000"),
        "{stderr}"
    );
    // The refusal is on the record, with the stop it sent (the contract, section 14).
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["verdict"], "failed", "{s:#}");
    assert_eq!(s["failure"]["node"], "hardware", "{s:#}");
    let reason = s["failure"]["reason"].as_str().unwrap_or_default();
    assert!(
        reason.contains("joint 1 (`lwr_a1`) q = 0.300000 rad"),
        "{s:#}"
    );
    let stop = &s["inputs"]["stop"];
    assert_eq!(stop["reason"], "failed", "{s:#}");
    assert_eq!(stop["acknowledged"], true, "{s:#}");
    assert_eq!(
        (stop["last_tick"].as_u64(), stop["ack_tick"].as_u64()),
        (Some(0), Some(0)),
        "{s:#}"
    );
    assert_eq!(s["ticks"], 0, "{s:#}");
    assert_refused_by_hardware(
        &out.join("run"),
        &stderr,
        &["does not start where", "joint 1 (`lwr_a1`)"],
    );
    // No emulator of the launcher's own: the robot is the external one.
    assert!(node_pids("emulator_node", &p).len() == 1);
    let (timing, log) = stop_emulator(robot);
    // The robot got the stop before any command, and held still.
    assert_eq!(timing["stop"]["reason"], "failed", "{timing}\n{log}");
    assert_eq!(timing["stop"]["tick"], 0, "{timing}");
    assert_eq!(timing["max_abs_tau_nm"][0], 0.0, "{timing}");
    assert!(node_pids("_node", &p).is_empty());
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
}

/// `summary.json` of a run whose start the robot refused: `failed`, `failure.node =
/// "hardware"`, the reason with `needles`; the launcher's error says the robot refused.
fn assert_refused_by_hardware(out: &Path, stderr: &str, needles: &[&str]) {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["verdict"], "failed", "{s}");
    assert_eq!(s["failure"]["node"], "hardware", "{s}");
    let reason = s["failure"]["reason"].as_str().unwrap_or_default();
    for n in needles {
        assert!(reason.contains(n), "reason lacks `{n}`: {reason}");
    }
    assert!(
        stderr.contains("the robot (hardware) refused the start of node bridge"),
        "{stderr}"
    );
    assert!(!stderr.contains("exited while starting"), "{stderr}");
}

#[test]
fn a_robot_silent_at_the_start_is_on_the_record() {
    let _m = machine();
    let out = temp_dir("esilent");
    std::fs::create_dir_all(&out).unwrap();
    // Nobody at the robot's address; the bridge waits half a second for a first state.
    let sc = scenario_at(
        &out.join("run.toml"),
        5.0,
        free_ports(),
        "startup_timeout_s = 0.5",
        |t| t,
    );
    let p = prefix("en");
    let robot = free_ports().1;
    let o = launcher_in("realtime", &sc, &out.join("run"), &p)
        .args(["--robot", &format!("127.0.0.1:{robot}")])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{stderr}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["verdict"], "failed", "{s:#}");
    assert_eq!(s["failure"]["node"], "hardware", "{s:#}");
    let reason = s["failure"]["reason"].as_str().unwrap_or_default();
    assert!(reason.contains("no valid state from the robot"), "{s:#}");
    assert_refused_by_hardware(
        &out.join("run"),
        &stderr,
        &["no valid state from the robot"],
    );
    let stop = &s["inputs"]["stop"];
    assert_eq!(stop["reason"], "failed", "{s:#}");
    assert_eq!(stop["acknowledged"], false, "{s:#}");
    assert_eq!(stop["packets_sent"], 20, "{s:#}");
    assert_eq!(s["ticks"], 0, "{s:#}");
    assert!(node_pids("_node", &p).is_empty());
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    remove_run(&out);
}

#[test]
fn bad_robot_flags_are_refused_naming_the_flag() {
    let out = temp_dir("eflags");
    let sc = scenario(1.0, &out, free_ports(), "");
    // `--robot` without the bridge.
    let o = support::launcher()
        .args([
            "run",
            "--mode",
            "realtime",
            "--no-figures",
            "--robot",
            "127.0.0.1:47999",
        ])
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("--robot needs --plant bridge"),
        "{e}"
    );
    // The emulator's phase and drift.
    for (flag, what) in [
        ("--phase=1.5", "--phase must be within 0 and 1"),
        ("--phase=-0.1", "--phase must be within 0 and 1"),
        (
            "--drift-ppm=5000",
            "--drift-ppm must be within -1000 and 1000",
        ),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_emulator_node"))
            .arg("--scenario")
            .arg(&sc)
            .arg(flag)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains(what), "{flag}: {e}");
    }
    let _ = std::fs::remove_file(&sc);
}
