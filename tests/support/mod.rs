//! Helpers of the tests that spawn `launcher run` and its node processes: unique iceoryx2
//! prefixes and folders per test, and checks that nothing of a run is left behind.
#![allow(dead_code, clippy::unwrap_used)]

pub mod bridge_kit;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn prefix(tag: &str) -> String {
    format!("t{}{tag}_", std::process::id())
}

pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("launcher-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Removes a run's folder and the scenario file a test wrote beside it (`out.toml`).
pub fn remove_run(out: &Path) {
    let _ = std::fs::remove_dir_all(out);
    let _ = std::fs::remove_file(out.with_extension("toml"));
}

pub fn launcher() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_launcher"));
    c.current_dir(repo()).stdin(Stdio::null());
    c
}

/// Files of the run's prefix left in /dev/shm or under /tmp/iceoryx2.
pub fn leftovers(prefix: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut dirs = vec![PathBuf::from("/dev/shm"), PathBuf::from("/tmp/iceoryx2")];
    while let Some(d) = dirs.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if e.file_name().to_string_lossy().starts_with(prefix) {
                found.push(p);
            }
        }
    }
    found
}

/// Node processes whose command line names `prefix`.
pub fn live_nodes(prefix: &str) -> Vec<u32> {
    let mut pids = Vec::new();
    let Ok(rd) = std::fs::read_dir("/proc") else {
        return pids;
    };
    for e in rd.flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(cmd) = std::fs::read(e.path().join("cmdline")) else {
            continue;
        };
        let cmd = String::from_utf8_lossy(&cmd);
        if cmd.contains("_node") && cmd.contains(prefix) {
            pids.push(pid);
        }
    }
    pids
}

/// A paper scenario cut to `duration_s`, written beside `out` with the robot path made
/// absolute.
pub fn short_scenario(name: &str, duration_s: f64, out: &Path) -> PathBuf {
    let text = std::fs::read_to_string(repo().join(format!("scenarios/{name}.toml")))
        .expect("read")
        .replace("duration_s = 60.0", &format!("duration_s = {duration_s:?}"))
        // A settle window longer than the run is refused: the run is judged whole.
        .replace(
            "settle_window_s = 5.0",
            &format!("settle_window_s = {:?}", duration_s.min(5.0)),
        )
        .replace("../robots/", &format!("{}/robots/", repo().display()));
    let path = out.with_extension("toml");
    std::fs::write(&path, text).expect("write");
    path
}

/// `launcher run` of the paper scenario in lock-step, in the background, once all four nodes
/// are up.
pub fn start_lockstep_run(out: &Path, prefix: &str) -> Child {
    let mut c = launcher();
    run_args(
        &mut c,
        "scenarios/paper_passivity.toml",
        "lockstep",
        out,
        prefix,
    );
    let child = c
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    assert!(
        wait_for(|| live_nodes(prefix).len() == 4, Duration::from_secs(20)),
        "nodes did not start"
    );
    child
}

pub fn run_args(c: &mut Command, scenario: &str, mode: &str, out: &Path, prefix: &str) {
    c.args([
        "run",
        scenario,
        "--mode",
        mode,
        "--no-figures",
        "--prefix",
        prefix,
        "--out",
    ])
    .arg(out);
}

pub fn wait_for(mut f: impl FnMut() -> bool, limit: Duration) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    f()
}

pub fn kill(child: &Child, sig: i32) {
    // SAFETY: kill(2) on our own child.
    unsafe { libc_kill(child.id() as i32, sig) };
}

unsafe extern "C" {
    #[link_name = "kill"]
    fn libc_kill(pid: i32, sig: i32) -> i32;
}

/// Reads a run's `summary.json`.
pub fn summary(out: &Path) -> serde_json::Value {
    let text = std::fs::read(out.join("summary.json")).expect("summary.json");
    serde_json::from_slice(&text).expect("summary is JSON")
}

/// A paper scenario with `edit` applied to its text, written to `path` with the robot path
/// made absolute.
pub fn edited_scenario(name: &str, path: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo().join(format!("scenarios/{name}.toml")))
        .expect("read")
        .replace("../robots/", &format!("{}/robots/", repo().display()));
    std::fs::write(path, edit(text)).expect("write");
    path.to_path_buf()
}

/// `launcher run SCENARIO --mode MODE` with extra arguments, to completion.
pub fn run_to_end(
    scenario: &Path,
    mode: &str,
    out: &Path,
    prefix: &str,
    extra: &[&str],
) -> std::process::Output {
    let mut c = launcher();
    run_args(&mut c, &scenario.to_string_lossy(), mode, out, prefix);
    c.args(extra).output().expect("launcher run")
}

/// The monotonic clock the nodes stamp their messages with (ns).
pub fn now_ns() -> u64 {
    transport::deadline::now_ns()
}

/// Signals a process by pid.
pub fn kill_pid(pid: u32, sig: i32) {
    // SAFETY: kill(2) with a pid the test found among its own run's nodes.
    unsafe { libc_kill(pid as i32, sig) };
}

/// The pid of the node binary `bin` (e.g. `arm_node`) of the run `prefix`.
pub fn node_pid(prefix: &str, bin: &str) -> Option<u32> {
    live_nodes(prefix).into_iter().find(|pid| {
        std::fs::read(format!("/proc/{pid}/cmdline"))
            .map(|c| String::from_utf8_lossy(&c).contains(bin))
            .unwrap_or(false)
    })
}

/// A real-time run that ran to its end: exit 0, or, when the host held a loop back for tens of
/// ms (other tests and agents on 2 cores), exit 1 with the stale watchdog's latch as the
/// failure (README, "Verdict": the run is then no measurement of the controllers, and says so).
pub fn assert_ran_to_its_end(r: &std::process::Output, out: &std::path::Path) -> serde_json::Value {
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary"))
            .expect("json");
    if r.status.code() == Some(1) && summary["failure"]["reason"] == "stale" {
        eprintln!("host stall: {} latched stale", summary["failure"]["node"]);
        assert_eq!(summary["verdict"], "failed");
    } else {
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    summary
}

/// Real-time runs measure wall time: within one test binary they run alone, the other runs
/// (lock-step, which hogs its CPU) beside each other.
static MACHINE: std::sync::RwLock<()> = std::sync::RwLock::new(());

/// Held by a real-time test: no other run of this test binary meanwhile.
pub fn realtime_alone() -> std::sync::RwLockWriteGuard<'static, ()> {
    MACHINE.write().unwrap_or_else(|e| e.into_inner())
}

/// Held by any other test that runs the nodes.
pub fn beside_others() -> std::sync::RwLockReadGuard<'static, ()> {
    MACHINE.read().unwrap_or_else(|e| e.into_inner())
}
