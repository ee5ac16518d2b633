//! Broken input through the real launcher, as a user meets it: `launcher sim` and
//! `launcher run --mode lockstep` on broken scenarios, robots, files, folders and arguments.
//! Each must exit non-zero with a message that names the file and the key (or the argument)
//! and what was expected, and leave no node process and no shared-memory file behind.
#![allow(clippy::unwrap_used)]

mod support;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::Duration;
use support::*;

/// What the scenario argument is.
enum Input {
    /// The paper scenario with one text replaced (`from` must occur).
    Edit(&'static str, &'static str),
    /// A file with this text.
    Text(&'static str),
    /// The paper scenario pointing at a robot file with this text.
    Robot(&'static str),
    /// No file at all.
    Missing,
}

struct Case {
    name: &'static str,
    input: Input,
    /// Besides the scenario's path, the message must contain these.
    expect: &'static [&'static str],
}

const CASES: &[Case] = &[
    Case {
        name: "negative gain",
        input: Input::Edit("kp = [500.0", "kp = [-500.0"),
        expect: &["`base.kp[0]`", "non-negative", "-500"],
    },
    Case {
        name: "NaN gain",
        input: Input::Edit(
            "damping_ratio = 1.0",
            "kd = [300.0, nan, 300.0, 30.0, 30.0, 30.0]",
        ),
        expect: &["`arm.kd[1]`", "finite", "NaN"],
    },
    Case {
        name: "infinite gain",
        input: Input::Edit("kp = [500.0", "kp = [inf"),
        expect: &["`base.kp[0]`", "finite", "inf"],
    },
    Case {
        name: "T_b not a multiple of T_m",
        input: Input::Edit("t_b_s = 0.5", "t_b_s = 0.5005"),
        expect: &["`t_b_s`", "integer multiple", "t_m_s = 0.001"],
    },
    Case {
        name: "zero T_m",
        input: Input::Edit("t_m_s = 0.001", "t_m_s = 0.0"),
        expect: &["`t_m_s`", "positive number of seconds", "got 0"],
    },
    Case {
        name: "zero T_b",
        input: Input::Edit("t_b_s = 0.5", "t_b_s = 0"),
        expect: &["`t_b_s`", "positive number of seconds"],
    },
    Case {
        name: "negative duration",
        input: Input::Edit("duration_s = 60.0", "duration_s = -1.0"),
        expect: &["`duration_s`", "positive number of seconds", "-1"],
    },
    Case {
        name: "too long a run",
        input: Input::Edit("duration_s = 60.0", "duration_s = 1e12"),
        expect: &["`duration_s`", "need 1 to 1e10"],
    },
    Case {
        name: "a settle window longer than the run",
        input: Input::Edit("settle_window_s = 5.0", "settle_window_s = 61.0"),
        expect: &["`verdict.settle_window_s`", "longer than the run", "60 s"],
    },
    Case {
        name: "unknown top-level key",
        input: Input::Edit("t_b_s = 0.5", "t_b_s = 0.5\nspeed = 3"),
        expect: &["speed", "unknown field", "expected one of", "line 25"],
    },
    Case {
        name: "unknown key in a table",
        input: Input::Edit("[record]", "[record]\ncolour = 1"),
        expect: &["colour", "unknown field", "`every`", "`mcap`"],
    },
    Case {
        name: "missing key",
        input: Input::Edit("t_m_s = 0.001\n", ""),
        expect: &["missing field `t_m_s`"],
    },
    Case {
        name: "wrong type",
        input: Input::Edit("q_rad = [0.0, 0.6", "q_rad = [0.0, \"a\""),
        expect: &["q_rad", "invalid type", "expected f64"],
    },
    Case {
        name: "record.every zero",
        input: Input::Edit("every = 1", "every = 0"),
        expect: &["`record.every`", "at least 1"],
    },
    Case {
        name: "rotation error of pi or more",
        input: Input::Edit(
            "base_rot_error_rad = [0.1, -0.05, 0.05]",
            "base_rot_error_rad = [3.2, 0.0, 0.0]",
        ),
        expect: &["`initial.base_rot_error_rad`", "below pi"],
    },
    Case {
        name: "negative delay",
        input: Input::Edit(
            "seed = 1\n",
            "seed = 1\nstate_to_arm = { delay_s = -0.001 }\n",
        ),
        expect: &["`channels.state_to_arm.delay_s`", ">= 0", "-0.001"],
    },
    Case {
        name: "huge delay",
        input: Input::Edit("seed = 1\n", "seed = 1\npc_to_base = { delay_s = 4e9 }\n"),
        expect: &["`channels.pc_to_base.delay_s`", "buffer", "4000000000"],
    },
    Case {
        name: "drop probability above one",
        input: Input::Edit(
            "seed = 1\n",
            "seed = 1\nbase_to_plant = { drop_probability = 1.01 }\n",
        ),
        expect: &[
            "`channels.base_to_plant.drop_probability`",
            "between 0 and 1",
        ],
    },
    Case {
        name: "unknown channel",
        input: Input::Edit("seed = 1\n", "seed = 1\nbase_to_moon = { delay_s = 0.1 }\n"),
        expect: &["base_to_moon", "unknown field"],
    },
    Case {
        name: "zero stale periods",
        input: Input::Edit("\nstale_periods = 80", "\nstale_periods = 0"),
        expect: &["`watchdog.stale_periods`", "at least 1"],
    },
    Case {
        name: "zero base stale periods",
        input: Input::Edit("base_stale_periods = 20", "base_stale_periods = 0"),
        expect: &["`watchdog.base_stale_periods`", "at least 1"],
    },
    Case {
        name: "period below a microsecond",
        input: Input::Edit("t_m_s = 0.001", "t_m_s = 1e-12"),
        expect: &["`t_m_s`", "at least"],
    },
    Case {
        name: "missing URDF",
        input: Input::Edit(
            "robot = \"../robots/satellite_lwr.urdf\"",
            "robot = \"missing.urdf\"",
        ),
        expect: &[
            "`robot`",
            "missing.urdf",
            "cannot read URDF",
            "No such file",
        ],
    },
    Case {
        name: "broken URDF",
        input: Input::Robot("<robot name=\"x\"><link name=\"a\"></robot"),
        expect: &["`robot`", "broken.urdf", "cannot read URDF"],
    },
    Case {
        name: "URDF with the wrong number of joints",
        input: Input::Robot("<robot name=\"x\"><link name=\"a\"/></robot>"),
        expect: &["`robot`", "broken.urdf"],
    },
    Case {
        name: "not a TOML file",
        input: Input::Text("\u{7f}ELF this is { not toml ]]\n"),
        expect: &["TOML parse error", "line 1"],
    },
    Case {
        name: "empty file",
        input: Input::Text(""),
        expect: &["missing field `name`"],
    },
    Case {
        name: "missing scenario file",
        input: Input::Missing,
        expect: &["cannot read", "No such file"],
    },
    Case {
        name: "unknown bridge prediction",
        input: Input::Edit("[record]", "[bridge]\nprediction = \"smith\"\n\n[record]"),
        expect: &["prediction", "unknown variant `smith`", "`model` or `off`"],
    },
    Case {
        name: "bridge prediction shorter than the link's round trip",
        input: Input::Edit(
            "[record]",
            "[bridge]\nlink_delay_s = 0.04\ncommand_timeout_periods = 100\n\n[record]",
        ),
        expect: &[
            "`bridge.max_prediction_periods`",
            "round trip of 82 periods",
        ],
    },
    Case {
        name: "negative emulator mass scale",
        input: Input::Edit(
            "[record]",
            "[bridge]\nemulator_mass_scale = -1.0\n\n[record]",
        ),
        expect: &["`bridge.emulator_mass_scale`", "must be positive"],
    },
    Case {
        name: "spring budget with an initial energy of its own",
        input: Input::Edit(
            "e0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\ndeficit = \"paper\"",
            "e0 = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]\ndeficit = \"threshold\"\nbudget = \"spring\"",
        ),
        expect: &["`passivity.e0[1]`", "must be 0 with budget = \"spring\""],
    },
    Case {
        name: "a name that climbs out of out/",
        input: Input::Edit(
            "name = \"paper_passivity_printed\"",
            "name = \"../../escape\"",
        ),
        expect: &["`name`", "path separator", "../../escape"],
    },
    Case {
        name: "an empty name",
        input: Input::Edit("name = \"paper_passivity_printed\"", "name = \"\""),
        expect: &["`name`", "must not be empty"],
    },
    Case {
        name: "the root as a name",
        input: Input::Edit("name = \"paper_passivity_printed\"", "name = \"/\""),
        expect: &["`name`", "path separator"],
    },
    Case {
        name: "a hidden name",
        input: Input::Edit("name = \"paper_passivity_printed\"", "name = \"..\""),
        expect: &["`name`", "must not start with a dot"],
    },
    Case {
        name: "spring budget with the paper's deficit",
        input: Input::Edit("sampling = \"paper\"", "budget = \"spring\""),
        expect: &["`passivity.deficit`", "must be \"threshold\""],
    },
];

/// Writes the case's scenario (and robot) under `dir` and returns the scenario's path.
fn materialize(input: &Input, dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("scenario.toml");
    let paper =
        std::fs::read_to_string(repo().join("scenarios/paper_passivity_printed.toml")).unwrap();
    let robots = format!("{}/robots/", repo().display());
    let text = match input {
        Input::Edit(from, to) => {
            assert!(paper.contains(from), "stale case: `{from}`");
            paper.replacen(from, to, 1).replace("../robots/", &robots)
        }
        Input::Text(t) => t.to_string(),
        Input::Robot(urdf) => {
            std::fs::write(dir.join("broken.urdf"), urdf).unwrap();
            paper.replace("../robots/satellite_lwr.urdf", "broken.urdf")
        }
        Input::Missing => return dir.join("no-such-scenario.toml"),
    };
    std::fs::write(&path, text).unwrap();
    path
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The common promise: failed, said why, left nothing behind.
fn assert_refused(what: &str, o: &Output, needles: &[&str], prefix: Option<&str>) {
    let err = stderr(o);
    assert!(!o.status.success(), "{what}: accepted\n{err}");
    for n in needles {
        assert!(err.contains(n), "{what}: message lacks `{n}`:\n{err}");
    }
    assert!(
        err.matches("cannot read URDF").count() <= 1,
        "{what}: the cause is repeated:\n{err}"
    );
    assert!(
        !err.contains("panicked"),
        "{what}: a panic is not an error message:\n{err}"
    );
    if let Some(p) = prefix {
        assert!(
            wait_for(|| live_nodes(p).is_empty(), Duration::from_secs(2)),
            "{what}: node processes left: {:?}",
            live_nodes(p)
        );
        assert!(leftovers(p).is_empty(), "{what}: {:?}", leftovers(p));
    }
}

#[test]
fn broken_scenarios_are_refused_by_file_key_and_expectation() {
    let base = temp_dir("scn");
    for (i, case) in CASES.iter().enumerate() {
        let dir = base.join(format!("case{i}"));
        let scenario = materialize(&case.input, &dir);
        let mut needles = case.expect.to_vec();
        let shown = scenario.display().to_string();
        needles.push(&shown);
        let out = dir.join("out");

        let o = launcher()
            .args(["sim", "--no-figures", "--out"])
            .arg(&out)
            .arg(&scenario)
            .output()
            .unwrap();
        assert_refused(&format!("sim: {}", case.name), &o, &needles, None);
        assert!(!out.exists(), "sim: {}: wrote output", case.name);

        let prefix = format!("b{}c{i}_", std::process::id());
        let o = launcher()
            .args([
                "run",
                "--mode",
                "lockstep",
                "--no-figures",
                "--prefix",
                &prefix,
            ])
            .arg("--out")
            .arg(&out)
            .arg(&scenario)
            .output()
            .unwrap();
        assert_refused(&format!("run: {}", case.name), &o, &needles, Some(&prefix));
        assert!(!out.exists(), "run: {}: wrote output", case.name);
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn an_output_folder_that_cannot_be_written_fails_before_any_node_starts() {
    let dir = temp_dir("out");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let out = file.join("out");
    let scenario = "scenarios/paper_continuous.toml";
    let needles = [
        "--out",
        &*out.to_string_lossy(),
        "cannot create the output folder",
    ];

    let o = launcher()
        .args(["sim", scenario, "--no-figures", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_refused("sim: unwritable --out", &o, &needles, None);

    let prefix = format!("b{}out_", std::process::id());
    // -v: the launcher logs each node's ready report at debug level; none may appear.
    let o = launcher()
        .args([
            "-v",
            "run",
            scenario,
            "--no-figures",
            "--prefix",
            &prefix,
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_refused("run: unwritable --out", &o, &needles, Some(&prefix));
    let err = stderr(&o);
    assert!(!err.contains("ready"), "a node was started:\n{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_arguments_name_the_argument_and_the_choices() {
    let cases: &[(&[&str], &[&str])] = &[
        (
            &[
                "run",
                "scenarios/paper_passivity_printed.toml",
                "--frobnicate",
            ],
            &["--frobnicate", "unexpected argument"],
        ),
        (
            &[
                "run",
                "scenarios/paper_passivity_printed.toml",
                "--mode",
                "fast",
            ],
            &["--mode", "fast", "lockstep", "realtime"],
        ),
        (
            &[
                "sim",
                "scenarios/paper_passivity_printed.toml",
                "--speed",
                "2",
            ],
            &["--speed", "unexpected argument"],
        ),
        (&["run"], &["SCENARIO", "required"]),
        (&["jump"], &["jump", "unrecognized subcommand"]),
        (
            &[
                "run",
                "scenarios/paper_passivity_printed.toml",
                "--trigger",
                "sometimes",
            ],
            &["--trigger", "sometimes", "deadline", "state"],
        ),
    ];
    for (i, (args, needles)) in cases.iter().enumerate() {
        let prefix = format!("b{}arg{i}_", std::process::id());
        let o = launcher()
            .args(*args)
            .args(["--prefix", &prefix])
            .output()
            .unwrap();
        assert_refused(&args.join(" "), &o, needles, Some(&prefix));
        assert_eq!(o.status.code(), Some(2), "clap's usage error status");
    }
    // Impairments are parsed by the launcher itself: a usage exit, the argument named (not
    // the scenario file).
    let impair: &[(&str, &[&str])] = &[
        (
            "nowhere:delay_s=1",
            &["--impair", "`nowhere` is not a channel"],
        ),
        ("base:delay_s=soon", &["--impair", "`soon` is not a number"]),
        ("base:lag_s=1", &["--impair", "`lag_s`", "delay_s"]),
        (
            "base:delay_s=-1",
            &[
                "--impair base:delay_s=-1",
                "`channels.state_to_base.delay_s`",
                ">= 0",
            ],
        ),
    ];
    for (i, (arg, needles)) in impair.iter().enumerate() {
        let prefix = format!("b{}imp{i}_", std::process::id());
        for cmd in ["sim", "run"] {
            let o = launcher()
                .args([
                    cmd,
                    "scenarios/paper_passivity_printed.toml",
                    "--impair",
                    arg,
                ])
                .args(if cmd == "run" {
                    vec!["--prefix", &prefix]
                } else {
                    vec![]
                })
                .output()
                .unwrap();
            assert_refused(&format!("{cmd} --impair {arg}"), &o, needles, Some(&prefix));
            assert_eq!(o.status.code(), Some(2), "{cmd} --impair {arg}");
            assert!(
                !stderr(&o).contains("paper_passivity_printed.toml:"),
                "{cmd} --impair {arg} blames the file"
            );
        }
    }
}

/// An expected error (here a missing scenario) ends a node started by hand, and the launcher,
/// with one line naming the cause, even with `RUST_BACKTRACE=1`: no backtrace, no `Debug` form.
#[test]
fn expected_errors_carry_no_backtrace_with_rust_backtrace_set() {
    for (bin, name) in [
        (env!("CARGO_BIN_EXE_plant_node"), "plant_node"),
        (env!("CARGO_BIN_EXE_arm_node"), "arm_node"),
        (env!("CARGO_BIN_EXE_launcher"), "launcher"),
    ] {
        let mut c = std::process::Command::new(bin);
        if name == "launcher" {
            c.args(["sim", "/nonexistent/scenario.toml"]);
        } else {
            c.args([
                "--scenario",
                "/nonexistent/scenario.toml",
                "--prefix",
                "bt_",
            ]);
            c.args(["--out", "/nonexistent/out"]);
        }
        let o = c
            .env("RUST_BACKTRACE", "1")
            .stdin(Stdio::null())
            .output()
            .unwrap();
        let err = stderr(&o);
        assert!(!o.status.success(), "{name}: {err}");
        assert!(err.contains(&format!("{name}: error: ")), "{name}: {err}");
        assert!(err.contains("/nonexistent/scenario.toml"), "{name}: {err}");
        assert!(!err.to_lowercase().contains("backtrace"), "{name}: {err}");
        assert!(!err.contains("Error: "), "{name}: the Debug form: {err}");
    }
}

/// A prefix iceoryx2 cannot use is a usage error (status 2) that names `--prefix`, found
/// before the output folder is made: no empty folder is left.
#[test]
fn a_bad_prefix_exits_2_and_leaves_no_folder() {
    let dir = temp_dir("prefix");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out");
    for bad in ["a/b", ""] {
        let o = launcher()
            .args([
                "run",
                "scenarios/paper_passivity_printed.toml",
                "--no-figures",
            ])
            .args(["--prefix", bad, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "--prefix {bad:?}: {err}");
        assert!(err.contains("--prefix"), "--prefix {bad:?}: {err}");
        assert!(!out.exists(), "--prefix {bad:?}: left {}", out.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// After root ran, iceoryx2's shared directory is root's alone; another user gets a hint that
/// names the directory and the fix, not a bare `InsufficientPermissions`. Needs root and
/// `setpriv` to play the other user; says so and passes vacuously elsewhere.
#[test]
fn another_user_after_root_gets_a_hint_naming_the_shared_directory() {
    // SAFETY: geteuid(2) has no preconditions.
    let root = unsafe { libc_geteuid() } == 0;
    let setpriv = std::process::Command::new("setpriv")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !root || !setpriv {
        eprintln!("skipped: needs root and setpriv");
        return;
    }
    // Root's shared directory exists (the first run here made it root's).
    let o = launcher()
        .args([
            "run",
            "scenarios/paper_passivity_printed.toml",
            "--duration",
            "0.01",
        ])
        .args([
            "--no-figures",
            "--prefix",
            &format!("b{}own_", std::process::id()),
        ])
        .arg("--out")
        .arg(temp_dir("own-root"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let dir = temp_dir("own-user");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::set_permissions(&dir, std::os::unix::fs::PermissionsExt::from_mode(0o777)).unwrap();
    let o = std::process::Command::new("setpriv")
        .args(["--reuid=65534", "--regid=65534", "--clear-groups", "--"])
        .arg(env!("CARGO_BIN_EXE_launcher"))
        .args([
            "run",
            "scenarios/paper_passivity_printed.toml",
            "--duration",
            "0.01",
        ])
        .args([
            "--no-figures",
            "--prefix",
            &format!("b{}usr_", std::process::id()),
        ])
        .arg("--out")
        .arg(dir.join("out"))
        .current_dir(repo())
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let err = stderr(&o);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(temp_dir("own-root"));
    if o.status.success() {
        // The directory is open to others on this machine: nothing to hint.
        eprintln!("skipped: the shared directory is usable by another user here");
        return;
    }
    assert!(
        err.contains("InsufficientPermissions") || err.contains("PermissionDenied"),
        "{err}"
    );
    for n in ["/tmp/iceoryx2", "another user", "sudo rm -rf"] {
        assert!(err.contains(n), "lacks `{n}`:\n{err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_second_launcher_on_a_busy_prefix_is_refused_and_leaves_the_first_alone() {
    let (out1, out2) = (temp_dir("busy1"), temp_dir("busy2"));
    let prefix = format!("b{}busy_", std::process::id());
    let args = |out: &Path| {
        let mut c = launcher();
        c.args([
            "run",
            "scenarios/paper_passivity_printed.toml",
            "--mode",
            "lockstep",
            "--no-figures",
            "--prefix",
            &prefix,
            "--out",
        ])
        .arg(out);
        c
    };
    let first = args(&out1)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    assert!(
        wait_for(|| live_nodes(&prefix).len() == 4, Duration::from_secs(20)),
        "the first run did not start"
    );
    // Past the ready handshake (the plant is the last to start).
    std::thread::sleep(Duration::from_millis(500));
    let o = args(&out2).output().unwrap();
    let err = stderr(&o);
    assert!(!o.status.success(), "second run accepted:\n{err}");
    for n in ["another run is active", &*prefix, "--prefix"] {
        assert!(err.contains(n), "message lacks `{n}`:\n{err}");
    }
    // The first run is untouched: its four nodes still run, and it stops cleanly.
    assert_eq!(live_nodes(&prefix).len(), 4);
    // SAFETY: kill(2) on our own child.
    unsafe { libc_kill(first.id() as i32, 15) };
    let o = first.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
    assert!(
        wait_for(|| live_nodes(&prefix).is_empty(), Duration::from_secs(2)),
        "{:?}",
        live_nodes(&prefix)
    );
    assert!(leftovers(&prefix).is_empty(), "{:?}", leftovers(&prefix));
    assert!(out1.join("summary.json").exists());
    let _ = std::fs::remove_dir_all(&out1);
    let _ = std::fs::remove_dir_all(&out2);
}

unsafe extern "C" {
    #[link_name = "kill"]
    fn libc_kill(pid: i32, sig: i32) -> i32;
    #[link_name = "geteuid"]
    fn libc_geteuid() -> u32;
}
