//! `launcher run --plant bridge`: the hardware emulator and the bridge node in place of the
//! plant, over a real UDP link on loopback, in realtime mode. Each test has its own iceoryx2
//! prefix and its own ports, so they run in parallel with the others.

#![allow(clippy::unwrap_used)]

mod support;
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use support::{leftovers, prefix, repo, temp_dir};

/// Two loopback ports free right now.
fn free_ports() -> (u16, u16) {
    let a = UdpSocket::bind("127.0.0.1:0").unwrap();
    let b = UdpSocket::bind("127.0.0.1:0").unwrap();
    (
        a.local_addr().unwrap().port(),
        b.local_addr().unwrap().port(),
    )
}

/// The paper scenario cut to `duration_s`, with its own ports and `extra` bridge keys.
fn scenario(duration_s: f64, out: &Path, ports: (u16, u16), extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios/paper_passivity.toml"))
        .unwrap()
        .replace("duration_s = 60.0", &format!("duration_s = {duration_s:?}"))
        .replace("../robots/", &format!("{}/robots/", repo().display()));
    let text = format!(
        "{text}\n[bridge]\nbridge_addr = \"127.0.0.1:{}\"\nhardware_addr = \"127.0.0.1:{}\"\n{extra}\n",
        ports.0, ports.1
    );
    let path = out.with_extension("toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn launcher(scenario: &Path, out: &Path, prefix: &str) -> Command {
    launcher_in("realtime", scenario, out, prefix)
}

fn launcher_in(mode: &str, scenario: &Path, out: &Path, prefix: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_launcher"));
    c.current_dir(repo())
        .arg("run")
        .arg(scenario)
        .args(["--mode", mode, "--plant", "bridge", "--no-figures"])
        .arg("--out")
        .arg(out)
        .arg("--prefix")
        .arg(prefix);
    c
}

/// Pids of node processes named `bin` whose command line names `prefix`.
fn node_pids(bin: &str, prefix: &str) -> Vec<i32> {
    let mut pids = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<i32>() else {
            continue;
        };
        let Ok(cmd) = std::fs::read(e.path().join("cmdline")) else {
            continue;
        };
        let cmd = String::from_utf8_lossy(&cmd);
        if cmd.contains(bin) && cmd.contains(prefix) {
            pids.push(pid);
        }
    }
    pids
}

#[test]
fn bridge_and_emulator_run_the_paper_scenario_and_garbage_never_gets_in() {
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
    let o = launcher(&sc, &out, &p)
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
    assert!(summary["trip"].is_null(), "{summary:#}");
    assert_eq!(summary["mode"], "realtime");
    let link = &summary["inputs"]["link"];
    assert!(link["accepted"].as_u64().unwrap() >= 2900, "{link}");
    assert!(link["wrong_source"].as_u64().unwrap() > 100, "{link}");
    assert!(summary["timing"]["emulator"]["cycles"].as_u64().unwrap() > 2900);
    let rows = std::fs::read_to_string(out.join("recording.csv"))
        .unwrap()
        .lines()
        .count();
    assert!(rows > 2900, "{rows} rows");
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(node_pids("_node", &p).is_empty());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_silent_hardware_stops_the_run_with_a_named_error() {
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
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(node_pids("_node", &p).is_empty());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn lockstep_through_the_wire_records_exactly_what_the_simulation_records() {
    let (sim_out, run_out) = (temp_dir("lsim"), temp_dir("lrun"));
    let sc = scenario(2.0, &run_out, free_ports(), "");
    let p = prefix("bl");
    let s = Command::new(env!("CARGO_BIN_EXE_launcher"))
        .arg("sim")
        .arg(&sc)
        .args(["--no-figures", "--out"])
        .arg(&sim_out)
        .output()
        .unwrap();
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    let r = launcher_in("lockstep", &sc, &run_out, &p).output().unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let a = std::fs::read(sim_out.join("recording.csv")).unwrap();
    let b = std::fs::read(run_out.join("recording.csv")).unwrap();
    assert_eq!(a.len(), b.len());
    assert!(
        a == b,
        "the recording through the wire differs from the simulation's"
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(node_pids("_node", &p).is_empty());
    let _ = std::fs::remove_dir_all(&sim_out);
    let _ = std::fs::remove_dir_all(&run_out);
}

#[test]
fn a_frozen_bridge_puts_the_robot_into_its_safe_state_until_commands_resume() {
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
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let emu = &summary["timing"]["emulator"];
    assert!(emu["watchdog_trips"].as_u64().unwrap() >= 1, "{emu}");
    // 300 ms frozen, less the 20 periods of the timeout: about 280 periods of safe state.
    let safe = emu["safe_state_periods"].as_u64().unwrap();
    assert!(
        (150..=600).contains(&safe),
        "{safe} periods in the safe state"
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("safe state"), "{stderr}");
    assert!(
        stderr.contains("commands received: following them"),
        "{stderr}"
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    let _ = std::fs::remove_dir_all(&out);
}
