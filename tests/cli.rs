//! `launcher sim` and `launcher report` as a user runs them: the real binary, real files.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("launcher-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn launcher(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_launcher"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("launcher runs")
}

#[test]
fn sim_writes_recording_summary_and_figures() {
    let out = temp_dir("sim");
    let r = launcher(&[
        "sim".as_ref(),
        "scenarios/paper_continuous.toml".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["verdict"], "converged");
    for key in [
        "initial_pos",
        "final_pos",
        "max_pos",
        "initial_rot",
        "final_rot",
        "max_rot",
    ] {
        assert!(summary["base_error"][key].is_f64(), "{key}");
        assert!(summary["ee_error"][key].is_f64(), "{key}");
    }
    assert_eq!(
        summary["energy"]["min_per_dof"].as_array().map(Vec::len),
        Some(6)
    );
    assert_eq!(
        summary["energy"]["final_per_dof"].as_array().map(Vec::len),
        Some(6)
    );
    assert!(summary["pc"]["peak_force"].is_f64() && summary["pc"]["peak_torque"].is_f64());
    assert!(summary["wall_s"].is_f64());
    let csv = std::fs::read_to_string(out.join("recording.csv")).expect("csv");
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .is_some_and(|h| h.starts_with("t_s,base_err_x_m,"))
    );
    assert_eq!(lines.count(), 60_000);
    let figures = ["fig_errors.png", "fig_energy.png", "fig_pc.png"];
    for f in figures {
        assert!(
            std::fs::metadata(out.join(f))
                .map(|m| m.len() > 10_000)
                .unwrap_or(false),
            "{f}"
        );
        std::fs::remove_file(out.join(f)).expect("remove");
    }
    // `report` draws them again from the recording alone.
    let r = launcher(&["report".as_ref(), out.as_os_str()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in figures {
        assert!(out.join(f).exists(), "{f} redrawn");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_broken_scenario_is_refused_by_name_and_writes_nothing() {
    let out = temp_dir("broken");
    let bad = out.with_extension("toml");
    let text = std::fs::read_to_string(repo().join("scenarios/paper_passivity_printed.toml"))
        .expect("read")
        .replace("t_b_s = 0.5", "t_b_s = 0.3333")
        .replace("../robots/", &format!("{}/robots/", repo().display()));
    std::fs::write(&bad, text).expect("write");
    let r = launcher(&[
        "sim".as_ref(),
        bad.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(
        err.contains(&*bad.to_string_lossy()) && err.contains("`t_b_s`"),
        "{err}"
    );
    assert!(
        !Path::new(&out).exists(),
        "no output for a refused scenario"
    );
    let _ = std::fs::remove_file(&bad);
}

#[test]
fn report_on_a_folder_without_recording_fails_clearly() {
    let out = temp_dir("empty");
    std::fs::create_dir_all(&out).expect("mkdir");
    let r = launcher(&["report".as_ref(), out.as_os_str()]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("recording.csv"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn sweep_draws_the_maps_and_writes_the_grid() {
    let out = temp_dir("sweep");
    let r = launcher(&[
        "sweep".as_ref(),
        "scenarios/paper_multirate.toml".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
        "--duration".as_ref(),
        "2".as_ref(),
        "--x-steps".as_ref(),
        "2".as_ref(),
        "--y-steps".as_ref(),
        "2".as_ref(),
        "--tb-min".as_ref(),
        "0.001".as_ref(),
        "--tb-max".as_ref(),
        "0.5".as_ref(),
        "--budget".as_ref(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).expect("json"))
            .expect("parse");
    assert_eq!(json["x"].as_array().map(Vec::len), Some(2));
    assert_eq!(json["pc_off"].as_array().map(Vec::len), Some(4));
    assert_eq!(json["pc_on"].as_array().map(Vec::len), Some(4));
    assert_eq!(json["pc_budget"].as_array().map(Vec::len), Some(4));
    for f in ["sweep_pc_off.png", "sweep_pc_on.png", "sweep_pc_budget.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let bad = launcher(&[
        "sweep".as_ref(),
        "scenarios/paper_multirate.toml".as_ref(),
        "--tb-min".as_ref(),
        "0".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--tb-min"));
    let _ = std::fs::remove_dir_all(&out);
}

/// `sweep` without `--out`, twice: each gets a fresh `out/<scenario>-sweep-<time>/`, as `sim`
/// and `run` do (the second is not refused). `--y base-delay` has its own range (delays in ms,
/// whole fast periods), and a delay that has to be rounded is said.
#[test]
fn sweep_without_out_twice_writes_two_fresh_folders_and_base_delay_has_its_own_range() {
    let cwd = temp_dir("sweep-fresh");
    std::fs::create_dir_all(&cwd).unwrap();
    let scenario = repo().join("scenarios/paper_multirate.toml");
    let sweep = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_launcher"))
            .current_dir(&cwd)
            .arg("sweep")
            .arg(&scenario)
            .args(["--duration", "0.2", "--x-steps", "1", "--y-steps", "2"])
            .args(["--tb-min", "0.01", "--tb-max", "0.01", "--y", "base-delay"])
            .args(extra)
            .output()
            .expect("launcher runs")
    };
    let first = sweep(&[]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let second = sweep(&["--y-max", "2.4"]);
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(second.status.success(), "{err}");
    assert!(
        err.contains("rounded (ms): 2.4 -> 2"),
        "the rounding of 2.4 ms is not said:\n{err}"
    );
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(cwd.join("out"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    dirs.sort();
    assert_eq!(dirs.len(), 2, "{dirs:?}");
    let ys: Vec<serde_json::Value> = dirs
        .iter()
        .map(|d| {
            let name = d.file_name().unwrap().to_string_lossy().into_owned();
            assert!(name.starts_with("paper_multirate-sweep-"), "{name}");
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(d.join("sweep.json")).unwrap())
                    .unwrap();
            json["y"].clone()
        })
        .collect();
    // Both orders of the two folders' names hold the same two grids.
    let expect = [
        serde_json::json!([0.0, 35.0]),
        serde_json::json!([0.0, 2.0]),
    ];
    assert!(
        ys == expect || ys == [expect[1].clone(), expect[0].clone()],
        "{ys:?}"
    );
    let _ = std::fs::remove_dir_all(&cwd);
}

/// On a terminal the end of `sim` is a few lines a person reads, the JSON only in the file;
/// on a pipe (every other test here) stdout is the JSON. The terminal is `script`'s
/// pseudo-terminal; where `script` is missing the test says so and passes vacuously.
#[test]
fn on_a_terminal_the_summary_is_short_and_the_json_stays_in_the_file() {
    let out = temp_dir("tty");
    let cmd = format!(
        "{} sim scenarios/paper_continuous.toml --duration 0.5 --no-figures --out {}",
        env!("CARGO_BIN_EXE_launcher"),
        out.display()
    );
    let Ok(o) = Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .current_dir(repo())
        .output()
    else {
        eprintln!("skipped: no `script` to make a terminal");
        return;
    };
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}");
    assert!(text.contains("the whole summary:"), "{text}");
    assert!(!text.contains("\"verdict\""), "JSON on a terminal:\n{text}");
    assert!(text.lines().count() < 15, "{text}");
    let json = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(json.contains("\"verdict\""), "{json}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn sim_interrupted_with_sigint_finishes_its_files() {
    let out = temp_dir("sigint");
    let mut child = Command::new(env!("CARGO_BIN_EXE_launcher"))
        .args([
            "sim",
            "scenarios/paper_passivity_printed.toml",
            "--no-figures",
            "--out",
        ])
        .arg(&out)
        .current_dir(repo())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("spawn");
    // Long enough to be inside the loop, short of the 60 s run's end (several seconds here).
    std::thread::sleep(std::time::Duration::from_millis(400));
    // SAFETY: kill(2) on our own child.
    unsafe { libc_kill(child.id() as i32, 2) };
    assert_eq!(
        child.wait().expect("wait").code(),
        Some(130),
        "SIGINT: exit 130"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["verdict"], "interrupted");
    assert!(summary["base_error"]["settled_pos"].is_null());
    let ticks = summary["ticks"].as_u64().expect("ticks");
    assert!(
        ticks > 0 && ticks < 60_000,
        "{ticks} periods: not interrupted?"
    );
    let rows = std::fs::read_to_string(out.join("recording.csv"))
        .expect("csv")
        .lines()
        .count() as u64;
    assert_eq!(rows, ticks + 1);
    let mcap = std::fs::read(out.join("recording.mcap")).expect("mcap");
    let s = mcap::read::Summary::read(&mcap)
        .expect("readable")
        .expect("a summary section");
    assert_eq!(
        s.stats.expect("statistics").message_count,
        sim::recording_channels::messages_for(ticks)
    );
    let _ = std::fs::remove_dir_all(&out);
}

unsafe extern "C" {
    #[link_name = "kill"]
    fn libc_kill(pid: i32, sig: i32) -> i32;
}
