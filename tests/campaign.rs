//! `launcher campaign` as a user runs it: run i reproduced by `launcher sim` bit for bit, shards
//! merged equal to one unsharded run row for row, a campaign killed (SIGKILL) at random points
//! and resumed loses, tears and repeats no row, Ctrl-C leaves a valid file, bad dispersions are
//! refused naming the file and the key. Runs of 6 s of the paper scenario (about 0.4 s each).

use campaign::Row;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("launcher-campaign-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn launcher(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_launcher"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("launcher runs")
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "{:?}\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A campaign of `runs` 6 s runs of the paper scenario with the PC, dispersing a model mass and
/// inertia, `T_b`, an initial error and a channel's delay and losses.
fn campaign_file(dir: &Path, runs: u64) -> PathBuf {
    let p = dir.join("c.toml");
    let text = format!(
        r#"name = "test"
scenario = {:?}
runs = {runs}
seed = 26
duration_s = 6.0
[[disperse]]
key = "model.link.satellite.mass_kg"
dist = "uniform"
apply = "scale"
low = 0.9
high = 1.1
[[disperse]]
key = "model.link.satellite.inertia_kgm2"
dist = "uniform"
apply = "scale"
low = 0.9
high = 1.1
[[disperse]]
key = "t_b_s"
dist = "uniform"
low = 0.4
high = 0.6
step = 0.001
[[disperse]]
key = "initial.base_pos_error_m"
dist = "uniform"
apply = "scale"
low = 0.5
high = 1.5
[[disperse]]
key = "channels.base_to_plant.delay_s"
dist = "uniform"
low = 0.0
high = 0.02
[[disperse]]
key = "channels.base_to_plant.drop_probability"
dist = "uniform"
low = 0.0
high = 0.01
"#,
        repo()
            .join("scenarios/paper_passivity.toml")
            .display()
            .to_string()
    );
    std::fs::write(&p, text).expect("write campaign");
    p
}

fn rows(path: &Path) -> Vec<Row> {
    let c = campaign::results_file::read(path).expect("a valid results file");
    assert_eq!(c.torn_tail, 0, "{}: torn", path.display());
    let mut r = c.rows;
    r.sort_by_key(|r| r.run);
    r
}

fn without_wall(rows: &[Row]) -> Vec<Row> {
    rows.iter().map(Row::without_wall).collect()
}

fn run_campaign(file: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args: Vec<&std::ffi::OsStr> = vec![
        "campaign".as_ref(),
        "run".as_ref(),
        file.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ];
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    launcher(&args)
}

#[test]
fn show_run_i_is_a_scenario_sim_runs_to_the_same_result_bit_for_bit() {
    let d = temp_dir("show");
    let file = campaign_file(&d, 4);
    ok(&run_campaign(&file, &d.join("out"), &["--jobs", "2"]));
    let rows = rows(&d.join("out/results.jsonl"));
    assert_eq!(rows.iter().map(|r| r.run).collect::<Vec<_>>(), [0, 1, 2, 3]);
    for i in [1u64, 3] {
        let scenario = d.join(format!("run{i}.toml"));
        ok(&launcher(&[
            "campaign".as_ref(),
            "show".as_ref(),
            file.as_os_str(),
            "--run".as_ref(),
            i.to_string().as_ref(),
            "--out".as_ref(),
            scenario.as_os_str(),
        ]));
        let sim_out = d.join(format!("sim{i}"));
        ok(&launcher(&[
            "sim".as_ref(),
            scenario.as_os_str(),
            "--out".as_ref(),
            sim_out.as_os_str(),
            "--no-figures".as_ref(),
        ]));
        let s: sim::Summary = {
            let v: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(sim_out.join("summary.json")).expect("summary"),
            )
            .expect("json");
            // Only the fields a row holds are compared; the summary is read field by field.
            summary_from_json(&v)
        };
        let setup = scenario::Setup::load(&scenario).expect("the shown scenario loads");
        let row = &rows[i as usize];
        let from_sim =
            campaign::row_of(i, row.values.clone(), row.redraws, &s, setup.verdict(), 0.0);
        assert_eq!(from_sim, row.without_wall(), "run {i}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The fields of `summary.json` a row is made of, as a `sim::Summary`.
fn summary_from_json(v: &serde_json::Value) -> sim::Summary {
    let f = |p: &str| v.pointer(p).and_then(serde_json::Value::as_f64);
    let err = |side: &str| sim::ErrorSummary {
        initial_pos: f(&format!("/{side}/initial_pos")).expect("initial_pos"),
        final_pos: f(&format!("/{side}/final_pos")).expect("final_pos"),
        max_pos: f(&format!("/{side}/max_pos")).expect("max_pos"),
        initial_rot: f(&format!("/{side}/initial_rot")).expect("initial_rot"),
        final_rot: f(&format!("/{side}/final_rot")).expect("final_rot"),
        max_rot: f(&format!("/{side}/max_rot")).expect("max_rot"),
        settled_pos: f(&format!("/{side}/settled_pos")),
        settled_rot: f(&format!("/{side}/settled_rot")),
    };
    let min: Vec<f64> = v["energy"]["min_per_dof"]
        .as_array()
        .expect("min_per_dof")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect();
    let verdict = match v["verdict"].as_str().expect("verdict") {
        "converged" => sim::Verdict::Converged,
        "bounded" => sim::Verdict::Bounded,
        "diverged" => sim::Verdict::Diverged,
        "failed" => sim::Verdict::Failed,
        other => panic!("verdict {other}"),
    };
    let mut s = sim::Summary {
        verdict,
        base_error: err("base_error"),
        ee_error: err("ee_error"),
        simulated_s: f("/simulated_s").expect("simulated_s"),
        ..empty_summary()
    };
    s.energy.min_per_dof.copy_from_slice(&min);
    s.pc.peak_force = f("/pc/peak_force").expect("peak_force");
    s.pc.peak_torque = f("/pc/peak_torque").expect("peak_torque");
    s.pc.periods_active = v["pc"]["periods_active"].as_u64().expect("periods_active");
    s
}

/// A summary to fill in: the one of a zero-length run.
fn empty_summary() -> sim::Summary {
    sim::SummaryBuilder::new(1.0, 0.5, 1e-3).finish(
        "x",
        &scenario::VerdictRule::default(),
        sim::RunEnd::from(None),
        0.0,
    )
}

#[test]
fn merged_shards_equal_the_unsharded_campaign_row_for_row() {
    let d = temp_dir("shards");
    let file = campaign_file(&d, 6);
    ok(&run_campaign(&file, &d.join("whole"), &["--jobs", "2"]));
    let shards = d.join("shards");
    for k in 0..3 {
        ok(&run_campaign(
            &file,
            &shards,
            &["--jobs", "1", "--shard", &format!("{k}/3")],
        ));
    }
    let o = launcher(&["campaign".as_ref(), "merge".as_ref(), shards.as_os_str()]);
    ok(&o);
    let merged = rows(&shards.join("results.jsonl"));
    let whole = rows(&d.join("whole/results.jsonl"));
    assert_eq!(merged.len(), 6);
    assert_eq!(without_wall(&merged), without_wall(&whole));
    // The merged file is in run order, and a second merge is refused without --force.
    let c = campaign::results_file::read(&shards.join("results.jsonl")).expect("read");
    assert!(c.rows.windows(2).all(|w| w[0].run < w[1].run));
    let o = launcher(&["campaign".as_ref(), "merge".as_ref(), shards.as_os_str()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    // The report of the merged campaign: its counts are the rows', with their intervals.
    ok(&launcher(&[
        "campaign".as_ref(),
        "report".as_ref(),
        shards.as_os_str(),
    ]));
    let md = std::fs::read_to_string(shards.join("report.md")).expect("report.md");
    let converged = merged.iter().filter(|r| r.verdict == "converged").count();
    let (lo, hi) =
        campaign::wilson::wilson(converged as u64, 6, campaign::wilson::Z95).expect("n > 0");
    let line = format!(
        "| converged | {converged} | {:.1} % | {:.1} to {:.1} % |",
        100.0 * converged as f64 / 6.0,
        100.0 * lo,
        100.0 * hi
    );
    assert!(md.contains(&line), "{line} not in:\n{md}");
    assert!(
        md.contains("launcher campaign show") && md.contains("--run "),
        "{md}"
    );
    for f in ["campaign_settled_hist.png", "campaign_success_per_bin.png"] {
        assert!(shards.join(f).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The whole lines of the results file after its header (a torn last line not counted).
fn whole_rows(path: &Path) -> usize {
    std::fs::read(path)
        .map(|b| b.iter().filter(|&&c| c == b'\n').count().saturating_sub(1))
        .unwrap_or(0)
}

/// SplitMix64, for the kill times: the same sequence on every host (what it hits depends on
/// the host's speed, which is the point; the checks hold wherever it hits).
fn next(s: &mut u64) -> u64 {
    *s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *s;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[test]
fn a_campaign_killed_at_random_points_resumes_without_losing_or_repeating_a_row() {
    let d = temp_dir("kill");
    let runs = 10;
    let file = campaign_file(&d, runs);
    let out = d.join("out");
    let results = out.join("results.jsonl");
    let mut seed = 31u64;
    let mut kills = 0;
    let mut finished = false;
    for attempt in 0..40 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_launcher"))
            .args(["campaign", "run"])
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .args(["--jobs", "2"])
            .current_dir(repo())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn");
        // Killed at a point chosen by the campaign's progress, not by the clock alone (the
        // host's speed must not decide whether anything is killed): once the file has 0 or 1
        // more whole rows than at this start, plus 0 to 30 ms. After six kills it runs to
        // its end.
        // The Ctrl-C (attempt 3) once a row is written: the handler is in place by then.
        let more = if attempt == 3 { 1 } else { next(&mut seed) % 2 };
        let target = whole_rows(&results) + more as usize;
        let extra = Duration::from_millis(next(&mut seed) % 31);
        let t0 = std::time::Instant::now();
        while whole_rows(&results) < target && t0.elapsed() < Duration::from_secs(60) {
            if child.try_wait().expect("wait").is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        std::thread::sleep(extra);
        if kills >= 6 {
            let status = child.wait().expect("wait");
            assert!(status.success(), "{status:?}");
            finished = true;
            break;
        }
        if child.try_wait().expect("wait").is_some() {
            finished = true;
            break;
        }
        if attempt == 3 {
            // Ctrl-C: the runs in flight finish, the exit status says so, the file is valid.
            // SAFETY: a signal to our own child, by its pid.
            unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
            let status = child.wait().expect("wait");
            assert!(status.code() == Some(130) || status.success(), "{status:?}");
        } else {
            child.kill().expect("SIGKILL");
            child.wait().expect("wait");
            kills += 1;
        }
        if results.exists() {
            // Whatever the moment: a header and whole rows, each run at most once (read checks
            // it), a torn last line at worst (cut on the next start).
            let c = campaign::results_file::read(&results).expect("valid after a kill");
            assert!(c.rows.len() as u64 <= runs);
        }
    }
    assert!(finished, "the campaign never ended");
    assert!(kills >= 2, "only {kills} kills: the test did not test");
    let resumed = rows(&results);
    assert_eq!(
        resumed.iter().map(|r| r.run).collect::<Vec<_>>(),
        (0..runs).collect::<Vec<_>>()
    );
    // The same rows as a campaign run in one go.
    ok(&run_campaign(&file, &d.join("clean"), &["--jobs", "2"]));
    assert_eq!(
        without_wall(&resumed),
        without_wall(&rows(&d.join("clean/results.jsonl")))
    );
    // Run again on a complete file: nothing to do, nothing appended.
    let before = std::fs::read(&results).expect("read");
    ok(&run_campaign(&file, &out, &["--jobs", "2"]));
    assert_eq!(before, std::fs::read(&results).expect("read"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_campaigns_exit_non_zero_naming_the_file_and_key() {
    let d = temp_dir("bad");
    let file = campaign_file(&d, 4);
    let text = std::fs::read_to_string(&file)
        .expect("read")
        .replace("high = 0.6", "high = 0.3");
    std::fs::write(&file, text).expect("write");
    let o = run_campaign(&file, &d.join("out"), &[]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("c.toml: `disperse[2].high`: 0.3 is below low = 0.4"),
        "{e}"
    );
    assert!(
        !d.join("out").exists(),
        "a refused campaign wrote its folder"
    );
    let o = launcher(&[
        "campaign".as_ref(),
        "run".as_ref(),
        file.as_os_str(),
        "--shard".as_ref(),
        "3/3".as_ref(),
    ]);
    assert!(!o.status.success());
    let _ = std::fs::remove_dir_all(&d);
}
