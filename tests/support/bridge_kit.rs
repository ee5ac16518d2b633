//! Helpers of the bridge tests: free ports, scenarios with their own `[bridge]` table, the
//! launcher with `--plant bridge`, and an emulator started by hand (an external robot).
#![allow(dead_code, clippy::unwrap_used)]

use super::repo;
use std::io::Read;
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// Two loopback ports free right now.
pub fn free_ports() -> (u16, u16) {
    let a = UdpSocket::bind("127.0.0.1:0").unwrap();
    let b = UdpSocket::bind("127.0.0.1:0").unwrap();
    (
        a.local_addr().unwrap().port(),
        b.local_addr().unwrap().port(),
    )
}

/// `n` pairs of loopback ports, all different and free right now: for runs started side by
/// side, where a pair taken one at a time can be the pair of a run whose bridge has not bound
/// its port yet.
#[allow(dead_code)]
pub fn free_port_pairs(n: usize) -> Vec<(u16, u16)> {
    let held: Vec<(UdpSocket, UdpSocket)> = (0..n)
        .map(|_| {
            (
                UdpSocket::bind("127.0.0.1:0").unwrap(),
                UdpSocket::bind("127.0.0.1:0").unwrap(),
            )
        })
        .collect();
    held.iter()
        .map(|(a, b)| {
            (
                a.local_addr().unwrap().port(),
                b.local_addr().unwrap().port(),
            )
        })
        .collect()
}

/// The paper scenario with the PC that converges (`paper_passivity`) cut to `duration_s`, `edit` applied to its text, with its own ports and
/// `extra` bridge keys, written to `path`.
pub fn scenario_at(
    path: &Path,
    duration_s: f64,
    ports: (u16, u16),
    extra: &str,
    edit: impl Fn(String) -> String,
) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios/paper_passivity.toml"))
        .unwrap()
        .replace("duration_s = 60.0", &format!("duration_s = {duration_s:?}"))
        // A settle window longer than the run is refused: the run is judged whole.
        .replace(
            "settle_window_s = 5.0",
            &format!("settle_window_s = {:?}", duration_s.min(5.0)),
        )
        .replace("../robots/", &format!("{}/robots/", repo().display()));
    let text = format!(
        "{}\n[bridge]\nbridge_addr = \"127.0.0.1:{}\"\nhardware_addr = \"127.0.0.1:{}\"\n{extra}\n",
        edit(text),
        ports.0,
        ports.1
    );
    std::fs::write(path, text).unwrap();
    path.to_path_buf()
}

/// [`scenario_at`] beside `out`, unedited.
pub fn scenario(duration_s: f64, out: &Path, ports: (u16, u16), extra: &str) -> PathBuf {
    scenario_at(&out.with_extension("toml"), duration_s, ports, extra, |t| t)
}

/// `launcher run SCENARIO --mode MODE --plant bridge --no-figures` into `out` on `prefix`.
pub fn launcher_in(mode: &str, scenario: &Path, out: &Path, prefix: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_launcher"));
    c.current_dir(repo())
        .stdin(Stdio::null())
        .arg("run")
        .arg(scenario)
        .args(["--mode", mode, "--plant", "bridge", "--no-figures"])
        .arg("--out")
        .arg(out)
        .arg("--prefix")
        .arg(prefix);
    c
}

/// `launcher sim` of `scenario` into `out`, to completion.
pub fn sim(scenario: &Path, out: &Path) {
    let s = Command::new(env!("CARGO_BIN_EXE_launcher"))
        .arg("sim")
        .arg(scenario)
        .args(["--no-figures", "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
}

/// Pids of node processes named `bin` whose command line names `prefix`.
pub fn node_pids(bin: &str, prefix: &str) -> Vec<i32> {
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

/// The emulator started by hand, as an integrator starts a robot: real time, on the
/// scenario's `hardware_addr`, at `phase` of `T_m` and `drift_ppm` fast. `prefix` only marks
/// its command line (it uses no bus). `extra`: more flags (`--report-first`).
/// A hand-started emulator, killed when dropped unless [`stop_emulator`] stopped it: a test
/// that fails on its way must not leave a SCHED_FIFO robot running into the next tests.
pub struct Emulator(Option<Child>);

impl Drop for Emulator {
    fn drop(&mut self) {
        if let Some(mut child) = self.0.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

pub fn start_emulator(
    scenario: &Path,
    prefix: &str,
    phase: f64,
    drift_ppm: f64,
    extra: &[&str],
) -> Emulator {
    let child = Command::new(env!("CARGO_BIN_EXE_emulator_node"))
        .current_dir(repo())
        .stdin(Stdio::null())
        .arg("--scenario")
        .arg(scenario)
        .args(["--mode", "realtime", "--prefix", prefix])
        .arg(format!("--phase={phase}"))
        .arg(format!("--drift-ppm={drift_ppm}"))
        // A robot runs its cycle under its own real-time scheduler; where SCHED_FIFO is not
        // permitted the emulator says so once and runs on the default scheduler.
        .args(["--rt-priority", "80"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    Emulator(Some(child))
}

/// SIGTERM to a hand-started emulator; its closing `timing` report and its log.
pub fn stop_emulator(mut emulator: Emulator) -> (serde_json::Value, String) {
    let mut child = emulator.0.take().expect("a running emulator");
    // SAFETY: kill(2) on our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let status = child.wait().unwrap();
    let (mut out, mut err) = (String::new(), String::new());
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut out)
        .unwrap();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(status.success(), "emulator: {status}\n{err}");
    let timing = out
        .lines()
        .find_map(|l| l.strip_prefix("timing "))
        .map(|j| serde_json::from_str(j).unwrap())
        .unwrap_or(serde_json::Value::Null);
    (timing, err)
}

/// End-effector and base position and rotation errors at the end of a run (m, rad).
pub fn final_errors(summary: &serde_json::Value) -> [f64; 4] {
    let f = |g: &str, k: &str| summary[g][k].as_f64().unwrap();
    [
        f("ee_error", "final_pos"),
        f("ee_error", "final_rot"),
        f("base_error", "final_pos"),
        f("base_error", "final_rot"),
    ]
}
