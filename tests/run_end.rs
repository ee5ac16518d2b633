//! How runs end (issue 11): SIGINT before the settle window gives `interrupted` with nothing
//! settled measured and exit 130, in `sim` and in lock-step; a killed node gives `failed` in
//! that run's folder; an output folder of an earlier run is refused or a fresh one written;
//! bad usage exits 2 naming the flag.
#![allow(clippy::unwrap_used)]

mod support;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};
use support::*;

/// `t_s` of the last complete row of a recording being written, if any.
fn last_t(csv: &Path) -> Option<f64> {
    let mut f = std::fs::File::open(csv).ok()?;
    let len = f.metadata().ok()?.len();
    f.seek(SeekFrom::Start(len.saturating_sub(16_384))).ok()?;
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes).ok()?;
    let text = String::from_utf8_lossy(&bytes);
    let complete = &text[..text.rfind('\n')?];
    complete
        .rsplit('\n')
        .next()?
        .split(',')
        .next()?
        .parse()
        .ok()
}

/// Sends SIGINT to `child` once its recording has passed `t_s` of simulated time.
fn sigint_at(child: &Child, csv: &Path, t_s: f64) -> f64 {
    let t0 = Instant::now();
    loop {
        if let Some(t) = last_t(csv)
            && t >= t_s
        {
            kill(child, 2);
            return t;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "never reached {t_s} s"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The files of an interrupted run are finished: every recorded period in the CSV (whole
/// lines), the MCAP file with its summary section, `summary.json` saying what stopped it.
fn assert_interrupted(what: &str, out: &Path, sent_at: f64) {
    let s = summary(out);
    assert_eq!(s["verdict"], "interrupted", "{what}: {s}");
    assert_eq!(s["interrupted"]["signal"], "SIGINT", "{what}");
    assert!(
        s["stopped"].is_null() && s["failure"].is_null(),
        "{what}: {s}"
    );
    let t = s["interrupted"]["t_s"].as_f64().unwrap();
    assert!(
        t >= sent_at && t < 55.0,
        "{what}: stopped at {t} s, signal at {sent_at} s"
    );
    for e in ["base_error", "ee_error"] {
        for k in ["settled_pos", "settled_rot"] {
            assert!(s[e][k].is_null(), "{what}: {e}.{k} = {}", s[e][k]);
        }
        assert!(s[e]["max_pos"].is_f64(), "{what}");
    }
    let ticks = s["ticks"].as_u64().unwrap();
    assert_eq!(s["interrupted"]["ticks"].as_u64(), Some(ticks));
    assert!(
        (s["simulated_s"].as_f64().unwrap() - t).abs() < 1e-9,
        "{what}"
    );
    let csv = std::fs::read_to_string(out.join("recording.csv")).unwrap();
    assert!(csv.ends_with('\n'), "{what}: CSV ends inside a row");
    assert_eq!(csv.lines().count() as u64, ticks + 1, "{what}");
    let mcap = std::fs::read(out.join("recording.mcap")).unwrap();
    let m = mcap::read::Summary::read(&mcap)
        .unwrap()
        .unwrap_or_else(|| panic!("{what}: MCAP not finished"));
    assert_eq!(
        m.stats.unwrap().message_count,
        sim::recording_channels::messages_for(ticks),
        "{what}"
    );
    assert!(s["invocation"]["command_line"].is_string(), "{what}");
    assert!(s["invocation"]["scenario_sha1"].is_string(), "{what}");
}

#[test]
fn sigint_before_the_settle_window_gives_interrupted_with_nothing_settled_and_exit_130() {
    let base = temp_dir("sigint");
    let mut cases = Vec::new();
    for scenario in ["paper_multirate", "paper_passivity_printed"] {
        for at in [2.0, 9.5] {
            for mode in ["sim", "lockstep"] {
                cases.push((scenario, at, mode));
            }
        }
    }
    // Independent runs, all at once (each lock-step run on its own prefix).
    let handles: Vec<_> = cases
        .into_iter()
        .enumerate()
        .map(|(i, (scenario, at, mode))| {
            let out = base.join(format!("{scenario}-{at}-{mode}"));
            let p = prefix(&format!("si{i}"));
            std::thread::spawn(move || {
                let path = format!("scenarios/{scenario}.toml");
                let mut c = launcher();
                if mode == "sim" {
                    c.args(["sim", &path, "--no-figures", "--out"]).arg(&out);
                } else {
                    run_args(&mut c, &path, "lockstep", &out, &p);
                }
                let child = c
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap();
                let sent = sigint_at(&child, &out.join("recording.csv"), at);
                let o = child.wait_with_output().unwrap();
                let what = format!("{mode} {scenario} at {at} s");
                assert_eq!(o.status.code(), Some(130), "{what}: {}", stderr(&o));
                assert!(stderr(&o).contains("interrupted by SIGINT"), "{what}");
                assert_interrupted(&what, &out, sent);
                if mode == "lockstep" {
                    assert!(
                        live_nodes(&p).is_empty() && leftovers(&p).is_empty(),
                        "{what}"
                    );
                }
                // The figures of an interrupted run can be drawn; their title says so.
                let r = launcher().arg("report").arg(&out).output().unwrap();
                assert!(r.status.success(), "{what}: report: {}", stderr(&r));
                what
            })
        })
        .collect();
    for h in handles {
        let what = h.join().unwrap();
        eprintln!("{what}: interrupted, exit 130, files finished");
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_killed_controller_in_lock_step_fails_the_run_with_the_node_named() {
    // In lock-step the plant waits for the arm's answer: the dead arm must still be on the
    // record (it was not, issue 11), and the run fails with exit 1.
    let (out, p) = (temp_dir("lskill"), prefix("lk"));
    let mut c = launcher();
    run_args(
        &mut c,
        "scenarios/paper_passivity_printed.toml",
        "lockstep",
        &out,
        &p,
    );
    let child = c
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    assert!(wait_for(
        || last_t(&out.join("recording.csv")).is_some_and(|t| t > 1.0),
        Duration::from_secs(60)
    ));
    kill_pid(node_pid(&p, "arm_node").unwrap(), 9);
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("failed: node arm_ctrl exited"),
        "{}",
        stderr(&o)
    );
    let s = summary(&out);
    assert_eq!(s["verdict"], "failed");
    assert_eq!(s["failure"]["node"], "arm_ctrl");
    assert!(
        s["failure"]["status"].as_str().unwrap().contains('9'),
        "{s}"
    );
    assert!(s["failure"]["t_s"].as_f64().is_some_and(|t| t > 1.0), "{s}");
    let events = s["inputs"]["safe_state"].as_array().unwrap();
    assert!(
        events
            .iter()
            .any(|e| e["input"] == "arm" && e["reason"] == "dead"),
        "{events:?}"
    );
    for e in ["base_error", "ee_error"] {
        assert!(s[e]["settled_pos"].is_null());
    }
    assert!(live_nodes(&p).is_empty() && leftovers(&p).is_empty());
    remove_run(&out);
}

fn sim(args: &[&str], out: Option<&Path>) -> std::process::Output {
    let mut c = launcher();
    c.arg("sim").args(args);
    if let Some(out) = out {
        c.arg("--out").arg(out);
    }
    c.output().unwrap()
}

#[test]
fn a_folder_of_an_earlier_run_is_refused_or_replaced_never_mixed() {
    let dir = temp_dir("reuse");
    let out = dir.join("run");
    let short = ["scenarios/paper_continuous.toml", "--duration", "0.2"];
    let first = sim(&short, Some(&out));
    assert!(first.status.success(), "{}", stderr(&first));
    // stderr is a pipe here: no colour codes in it.
    assert!(!stderr(&first).contains('\x1b'), "{}", stderr(&first));
    let before = std::fs::read(out.join("summary.json")).unwrap();
    for f in ["recording.csv", "recording.mcap", "fig_errors.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    // Again into the same folder: refused, naming it, nothing touched.
    let again = sim(&short, Some(&out));
    assert_eq!(again.status.code(), Some(2), "{}", stderr(&again));
    let e = stderr(&again);
    assert!(
        e.contains(&*out.to_string_lossy()) && e.contains("earlier run") && e.contains("--force"),
        "{e}"
    );
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    // `run` refuses it too, before any node starts.
    let p = prefix("ru");
    let mut c = launcher();
    run_args(
        &mut c,
        "scenarios/paper_continuous.toml",
        "lockstep",
        &out,
        &p,
    );
    let r = c.output().unwrap();
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("earlier run"));
    assert!(live_nodes(&p).is_empty() && leftovers(&p).is_empty());
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    // --force with `mcap = false` and no figures: none of the earlier run's files is left.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let no_mcap = edited_scenario("paper_continuous", &dir.join("no_mcap.toml"), |t| {
        t.replace("mcap = true", "mcap = false")
    });
    let forced = sim(
        &[
            &*no_mcap.to_string_lossy(),
            "--duration",
            "0.1",
            "--no-figures",
            "--force",
        ],
        Some(&out),
    );
    assert!(forced.status.success(), "{}", stderr(&forced));
    for f in [
        "recording.mcap",
        "fig_errors.png",
        "fig_energy.png",
        "fig_pc.png",
    ] {
        assert!(
            !out.join(f).exists(),
            "{f} of the earlier run left beside the new one"
        );
    }
    assert_eq!(summary(&out)["ticks"], 100);
    assert!(
        out.join("notes.txt").exists(),
        "--force removed a file it did not write"
    );
    // Without --out: a fresh folder per run under out/, said where.
    let cwd = dir.join("cwd");
    std::fs::create_dir_all(&cwd).unwrap();
    let scenario = repo().join("scenarios/paper_continuous.toml");
    let mut folders = Vec::new();
    for _ in 0..2 {
        let o = launcher()
            .current_dir(&cwd)
            .arg("sim")
            .arg(&scenario)
            .args(["--duration", "0.05", "--no-figures"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let made: Vec<PathBuf> = std::fs::read_dir(cwd.join("out"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| !folders.contains(p))
            .collect();
        assert_eq!(made.len(), 1, "{made:?}");
        let name = made[0].file_name().unwrap().to_string_lossy().into_owned();
        assert!(name.starts_with("paper_continuous-20"), "{name}");
        assert!(stderr(&o).contains(&name), "where it went: {}", stderr(&o));
        assert!(made[0].join("summary.json").exists());
        folders.push(made[0].clone());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_usage_exits_2_and_names_the_flag_not_the_file() {
    let paper = "scenarios/paper_passivity_printed.toml";
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["run", paper, "--link-delay-ms", "5"],
            &["--link-delay-ms", "--plant bridge"],
        ),
        (
            &["run", paper, "--trigger", "state"],
            &["--trigger state", "--mode realtime"],
        ),
        (&["run", paper, "--cpu", "99"], &["--cpu 99", "allowed"]),
        (
            &["sim", paper, "--duration=-1"],
            &["--duration -1", "duration_s"],
        ),
        (
            &["sim", paper, "--impair", "base:delay_s=-1"],
            &["--impair base:delay_s=-1", ">= 0"],
        ),
        (
            &["run", paper, "--impair", "all:drop_probability=2"],
            &["--impair all:drop_probability=2"],
        ),
        (
            &["sweep", paper, "--x-steps", "100000", "--y-steps", "100000"],
            &["--x-steps 100000", "at most 4096"],
        ),
        (
            &["sweep", paper, "--y", "base-delay", "--y-max", "5000"],
            &["--y-min/--y-max", "base command delay", "delay_s"],
        ),
        (&["sweep", paper, "--duration=-2"], &["--duration -2"]),
        // A negative number after a space is the value, for the project's own range checks
        // (not a flag `-1` for clap), and shows whole.
        (
            &["sim", paper, "--duration", "-1"],
            &["--duration -1", "duration_s"],
        ),
        (
            &["run", paper, "--duration", "-1"],
            &["--duration -1", "duration_s"],
        ),
        (
            &["sim", paper, "--pace", "-1"],
            &["--pace -1", "positive number"],
        ),
        (
            &["run", paper, "--pace", "-1"],
            &["--pace -1", "positive number"],
        ),
        (
            &["sweep", paper, "--y-min", "-10"],
            &["--y-min -10", "damping scale must be >= 0"],
        ),
        (
            &["sweep", paper, "--y", "base-delay", "--y-min", "-10"],
            &["--y-min -10", "delay must be >= 0 ms"],
        ),
        (
            &["sweep", paper, "--duration", "-2"],
            &["--duration -2", "duration_s"],
        ),
        // A delay shorter than half a fast period would be rounded to none.
        (
            &["sweep", paper, "--y", "base-delay", "--y-max", "0.3"],
            &[
                "--y-max 0.3",
                "shorter than half a fast period",
                "whole periods",
            ],
        ),
        // Lock-step has no clock: the real-time flags mean nothing there.
        (
            &["run", paper, "--trigger", "deadline"],
            &["--trigger deadline", "real time only", "--mode realtime"],
        ),
        (&["run", paper, "--no-rt"], &["--no-rt", "real time only"]),
        (
            &["run", paper, "--rt-priority", "50"],
            &["--rt-priority 50", "real time only"],
        ),
        (
            &["run", paper, "--placement", "free"],
            &["--placement free", "real time only"],
        ),
    ];
    for (i, (args, needles)) in cases.iter().enumerate() {
        let p = prefix(&format!("us{i}"));
        let mut c = launcher();
        c.args(*args);
        if args[0] == "run" {
            c.args(["--prefix", &p]);
        }
        let o = c.output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        for n in *needles {
            assert!(e.contains(n), "{args:?}: lacks `{n}`: {e}");
        }
        if args
            .iter()
            .any(|a| a.starts_with("--impair") || a.starts_with("--duration"))
        {
            assert!(
                !e.contains("paper_passivity_printed.toml:"),
                "{args:?} blames the file: {e}"
            );
        }
        assert!(
            live_nodes(&p).is_empty() && leftovers(&p).is_empty(),
            "{args:?}"
        );
    }
}

#[test]
fn report_names_a_missing_folder_once_with_a_hint_and_refuses_cut_recordings() {
    let dir = temp_dir("rep");
    let o = launcher()
        .arg("report")
        .arg(dir.join("nowhere"))
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("no such folder") && e.contains("launcher sim"),
        "{e}"
    );
    assert_eq!(e.matches("os error").count(), 0, "{e}");
    // A recording cut inside a row, as a killed plant leaves it.
    let out = dir.join("run");
    let r = sim(
        &[
            "scenarios/paper_continuous.toml",
            "--duration",
            "0.1",
            "--no-figures",
        ],
        Some(&out),
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let csv = out.join("recording.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::write(&csv, &text[..text.len() - 20]).unwrap();
    let o = launcher().arg("report").arg(&out).output().unwrap();
    let e = stderr(&o);
    assert!(!o.status.success());
    assert!(
        e.contains(&*csv.to_string_lossy()) && e.contains("line 101") && e.contains("truncated"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_interrupted_sweep_writes_what_is_done_marked_partial_and_exits_130() {
    let out = temp_dir("sweepint");
    let child = launcher()
        .args([
            "sweep",
            "scenarios/paper_multirate.toml",
            "--duration",
            "5",
            "--x-steps",
            "10",
            "--y-steps",
            "10",
            "--jobs",
            "2",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Past the first progress line (every 5 s without a terminal).
    std::thread::sleep(Duration::from_millis(5600));
    kill(&child, 2);
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(
        e.contains("sweep: ") && e.contains(" runs, "),
        "no progress line: {e}"
    );
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(s["partial"], true);
    let (done, total) = (
        s["runs_done"].as_u64().unwrap(),
        s["runs_total"].as_u64().unwrap(),
    );
    assert!(done > 0 && done < total, "{done} of {total}");
    let cells: Vec<&serde_json::Value> = s["pc_off"]
        .as_array()
        .unwrap()
        .iter()
        .chain(s["pc_on"].as_array().unwrap())
        .collect();
    assert_eq!(cells.len() as u64, total);
    let (xs, ys) = (s["x"].as_array().unwrap(), s["y"].as_array().unwrap());
    for (k, c) in s["pc_off"].as_array().unwrap().iter().enumerate() {
        assert_eq!(c["x"], xs[k % xs.len()], "cell {k}");
        assert_eq!(c["y"], ys[k / xs.len()], "cell {k}");
    }
    let run: Vec<_> = cells.iter().filter(|c| !c["verdict"].is_null()).collect();
    assert_eq!(run.len() as u64, done);
    assert!(run.iter().all(|c| c["max_error_ratio"].is_f64()));
    // A cell that ran to its end measured its settled error (only a guard stop leaves it
    // null, and that is a diverged cell).
    for c in &run {
        if c["verdict"] != "diverged" {
            assert!(c["settled_error_ratio"].is_f64(), "{c}");
        }
    }
    for f in ["sweep_pc_off.png", "sweep_pc_on.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    remove_run(&out);
}

#[test]
fn rust_log_overrides_the_filter_and_a_bad_one_is_said() {
    // Which targets `-v`/`-vv` raise (ours, not a dependency's) is the unit test
    // `logging::tests::verbosity_raises_only_our_crates`: no dependency of `sim` logs by the
    // hundred any more (the URDF parser that did is gone), so a count of lines cannot show it.
    let dir = temp_dir("vv");
    let run = |env: Option<&str>, v: bool, out: &str| {
        let mut c = launcher();
        c.env_remove("RUST_LOG");
        if let Some(e) = env {
            c.env("RUST_LOG", e);
        }
        if v {
            c.arg("-vv");
        }
        let o = c
            .args([
                "sim",
                "scenarios/paper_continuous.toml",
                "--duration",
                "0.01",
                "--no-figures",
                "--out",
            ])
            .arg(dir.join(out))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let running = |e: &str| {
        e.lines()
            .any(|l| l.contains("INFO") && l.contains("running"))
    };
    // The default and `-vv` show the info line; `RUST_LOG=warn` overrides both.
    assert!(running(&run(None, false, "a")));
    assert!(running(&run(None, true, "b")));
    let quiet = run(Some("warn"), true, "c");
    assert!(!running(&quiet), "{quiet}");
    // Per target: ours at warn, the rest at info, is the same as warn here.
    let per_target = run(Some("info,launcher=warn,sim=warn"), false, "d");
    assert!(!running(&per_target), "{per_target}");
    // A value the filter cannot read is said, and the default filter used.
    let bad = run(Some("launcher=loud"), false, "e");
    assert!(
        bad.contains("RUST_LOG=\"launcher=loud\"") && bad.contains("ignored") && running(&bad),
        "{bad}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The log lines written over a bar frame: in the raw terminal stream, a bar glyph stands
/// between the last line clearing (`ESC [2K`) and the line's level (`INFO`, `DEBUG`, `WARN`).
fn torn_lines(stream: &str) -> Vec<String> {
    let mut torn = Vec::new();
    for level in ["INFO", "DEBUG", "WARN"] {
        for (at, _) in stream.match_indices(level) {
            let before = &stream[..at];
            let line_start = before.rfind('\n').map_or(0, |n| n + 1);
            let glyph = before.rfind(['░', '█']);
            let clear = before.rfind("\x1b[2K");
            if let Some(g) = glyph
                && clear.is_none_or(|c| c < g)
            {
                let end = stream[at..].find('\n').map_or(stream.len(), |e| at + e);
                torn.push(stream[line_start.max(g)..end].to_string());
            }
        }
    }
    torn
}

#[test]
fn on_a_terminal_log_lines_and_the_progress_bar_do_not_tear() {
    // A pseudo-terminal from util-linux `script`; without it there is no terminal to test on.
    if std::process::Command::new("script")
        .arg("--version")
        .output()
        .is_err()
    {
        eprintln!("`script` not installed: no pseudo-terminal, not tested");
        return;
    }
    let (out, p) = (temp_dir("pty"), prefix("pt"));
    let cmd = format!(
        "{} -v run scenarios/paper_passivity_printed.toml --duration 3 --no-figures --prefix {p} --out {} > /dev/null",
        env!("CARGO_BIN_EXE_launcher"),
        out.display()
    );
    let o = std::process::Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .current_dir(repo())
        .env_remove("NO_COLOR")
        .env("COLUMNS", "160")
        .output()
        .unwrap();
    let stream = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{stream}");
    // The bar was drawn, the nodes' and the launcher's log lines went around it.
    assert!(
        stream.contains('░') || stream.contains('█'),
        "no bar drawn: {stream}"
    );
    assert!(stream.contains("ready"), "no node log lines: {stream}");
    let torn = torn_lines(&stream);
    assert!(
        torn.is_empty(),
        "log lines written over a bar frame: {torn:#?}"
    );
    assert!(live_nodes(&p).is_empty() && leftovers(&p).is_empty());
    remove_run(&out);
}

#[test]
fn a_log_line_after_a_bar_frame_without_its_clearing_is_seen_as_torn() {
    assert_eq!(
        torn_lines("░░░ 1.0/3.0 s\r2026-12-15T08:00:00Z  INFO x\n").len(),
        1
    );
    assert!(torn_lines("░░░ 1.0/3.0 s\x1b[1A\r\x1b[2K2026-12-15T08:00:00Z  INFO x\n").is_empty());
}

/// A full disk (a 300 kB tmpfs, mounted in a mount namespace of its own so that nothing of
/// this machine changes): the run fails with one error that names the file, no flood of
/// warnings. Needs root and `unshare`; says so and passes vacuously elsewhere.
#[test]
fn a_full_disk_is_one_error_naming_the_file_not_a_flood() {
    const MARK: &str = "--- the folder ---";
    let dir = temp_dir("full");
    std::fs::create_dir_all(&dir).unwrap();
    let probe = std::process::Command::new("unshare")
        .args(["--mount", "sh", "-c"])
        .arg(format!(
            "mount -t tmpfs -o size=300k tmpfs {}",
            dir.display()
        ))
        .output();
    if !probe.is_ok_and(|o| o.status.success()) {
        eprintln!("skipped: cannot mount a small tmpfs here (needs root and unshare)");
        return;
    }
    for cmd in ["sim", "run"] {
        let p = prefix(&format!("full{cmd}"));
        let script = format!(
            "mount -t tmpfs -o size=300k tmpfs {d} && {{ {l} {cmd} \
             scenarios/paper_passivity.toml --duration 5 --no-figures --out {d}/o {extra}; \
             rc=$?; echo; echo {MARK}; cat {d}/o/summary.json; ls -A {d}/o; exit $rc; }}",
            d = dir.display(),
            l = env!("CARGO_BIN_EXE_launcher"),
            extra = if cmd == "run" {
                format!("--prefix {p}")
            } else {
                String::new()
            },
        );
        let o = std::process::Command::new("unshare")
            .args(["--mount", "sh", "-c", &script])
            .current_dir(repo())
            .stdin(std::process::Stdio::null())
            .output()
            .unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{cmd}: {e}");
        assert!(e.contains("No space left on device"), "{cmd}: {e}");
        assert!(
            e.contains(&format!("{}/o/recording.", dir.display())),
            "{cmd}: the error names no file: {e}"
        );
        // No flood: a few lines (the run's own, the error, the timing table), none repeated.
        assert!(e.lines().count() < 25, "{cmd}: a flood of lines: {e}");
        let mut said = std::collections::BTreeMap::<&str, usize>::new();
        for l in e.lines() {
            // Without the time stamp.
            *said.entry(l.get(28..).unwrap_or(l)).or_default() += 1;
        }
        assert!(said.values().all(|&n| n <= 2), "{cmd}: repeated lines: {e}");
        assert!(
            e.matches("error logging message").count() <= 1,
            "{cmd}: {e}"
        );
        assert!(!e.contains("panicked"), "{cmd}: {e}");
        assert!(
            live_nodes(&p).is_empty() && leftovers(&p).is_empty(),
            "{cmd}: left behind"
        );
        // The summary still says how the run ended (its room was set aside at the start),
        // and the room is given back. The tmpfs lives only in the namespace: the script
        // printed what it held.
        let stdout = String::from_utf8_lossy(&o.stdout);
        let (_, held) = stdout.split_once(MARK).expect("the script's listing");
        let end = held.rfind('}').map_or(0, |i| i + 1);
        let summary: serde_json::Value =
            serde_json::from_str(&held[..end]).unwrap_or_else(|e| panic!("{cmd}: {e}: {held}"));
        assert_eq!(summary["verdict"], "failed", "{cmd}: {summary}");
        // `sim` says why; `run` says which node (the plant's error names the file above).
        let failure = &summary["failure"];
        let why = failure["reason"].as_str().unwrap_or("");
        match cmd {
            "sim" => assert!(
                failure["node"] == "recorder" && why.contains("No space left on device"),
                "{cmd}: {summary}"
            ),
            _ => assert!(
                failure["node"] == "plant" && why == "exited",
                "{cmd}: {summary}"
            ),
        }
        assert!(!held[end..].contains(".summary-room"), "{cmd}: {held}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
