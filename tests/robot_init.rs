//! `launcher init` as a user runs it: a public arm on the paper's satellite base, the scenario
//! written, loaded and run through `launcher sim`'s code; and bad input refused naming the
//! argument, with exit status 2 and no panic.
#![allow(clippy::unwrap_used)]

mod support;
use std::path::Path;
use support::*;

fn init(args: &[&str]) -> std::process::Output {
    launcher().arg("init").args(args).output().unwrap()
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// UR5 on the paper's satellite with the PC, for 20 simulated seconds: the written scenario
/// loads (the run starts) and its errors converge; the header says how it was made.
#[test]
fn init_on_ur5_writes_a_scenario_that_converges_with_the_pc() {
    let dir = temp_dir("init-ur5");
    let scenario = dir.join("ur5.toml");
    let out = dir.join("run");
    let o = init(&[
        "robots/public/ur5/ur5_robot.urdf",
        "--ee",
        "tool0",
        "--base-mass",
        "150",
        "--base-inertia",
        "38,20,23",
        "--duration",
        "20",
        "--output",
        scenario.to_str().unwrap(),
        "--sim-out",
        out.to_str().unwrap(),
        "--no-figures",
    ]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("manipulability w = "), "{err}");
    let text = std::fs::read_to_string(&scenario).unwrap();
    for needle in [
        "# Made by `launcher init robots/public/ur5/ur5_robot.urdf",
        "Delay margin of the sampled arm loop",
        "budget = \"spring\"",
        "sampling = \"exact\"",
        "enabled = true",
    ] {
        assert!(text.contains(needle), "{needle}\n{text}");
    }
    // The path rule: relative to the scenario's folder, resolving to the fixture.
    let robot = text
        .lines()
        .find_map(|l| l.strip_prefix("robot = \""))
        .and_then(|l| l.strip_suffix('"'))
        .unwrap();
    assert_eq!(
        dir.join(robot).canonicalize().unwrap(),
        repo()
            .join("robots/public/ur5/ur5_robot.urdf")
            .canonicalize()
            .unwrap()
    );
    let s = summary(&out);
    assert_eq!(s["verdict"], "converged", "{s}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The committed scenarios of the fixtures are what `launcher init` writes today (their
/// command is in their first line): a change to the generator shows as a diff here.
#[test]
fn the_committed_fixture_scenarios_are_what_init_writes() {
    let dir = temp_dir("init-committed");
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["ur5", "kinova", "xarm7", "panda"] {
        let committed = repo().join(format!("scenarios/robots/{name}.toml"));
        let text = std::fs::read_to_string(&committed).unwrap();
        let command = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# Made by `launcher init "))
            .and_then(|l| l.strip_suffix("`."))
            .unwrap_or_else(|| panic!("{name}: no command in the first line"));
        let fresh = dir.join(format!("{name}.toml"));
        let args: Vec<String> = command
            .split(' ')
            .map(|a| {
                if a == format!("scenarios/robots/{name}.toml") {
                    fresh.to_str().unwrap().to_string()
                } else {
                    a.to_string()
                }
            })
            .collect();
        let o = launcher()
            .arg("init")
            .args(&args)
            .arg("--no-sim")
            .output()
            .unwrap();
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let written = std::fs::read_to_string(&fresh).unwrap();
        // Only the paths differ: the fresh file lives elsewhere.
        let strip = |t: &str, at: &Path| -> String {
            t.lines()
                .filter(|l| !l.starts_with("robot = ") && !l.starts_with("# Made by"))
                .map(|l| l.to_string())
                .collect::<Vec<_>>()
                .join("\n")
                .replace(&at.display().to_string(), "")
        };
        assert_eq!(
            strip(&written, &dir),
            strip(&text, Path::new("scenarios/robots")),
            "{name}: scenarios/robots/{name}.toml is not what `launcher init` writes now"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_names_the_argument_and_exits_2() {
    let dir = temp_dir("init-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("x.toml");
    let out = out.to_str().unwrap();
    let ur5 = "robots/public/ur5/ur5_robot.urdf";
    let base = ["--base-mass", "150", "--base-inertia", "38,20,23"];
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        (
            [&[ur5, "--ee", "no_such_link"][..], &base[..]].concat(),
            &[
                "--ee no_such_link",
                "end-effector link `no_such_link` not found",
            ],
        ),
        (
            [&["robots/public/nope.urdf", "--ee", "tool0"][..], &base[..]].concat(),
            &["ROBOT robots/public/nope.urdf", "no such file"],
        ),
        (
            vec![
                ur5,
                "--ee",
                "tool0",
                "--base-mass",
                "-1",
                "--base-inertia",
                "1,1,1",
            ],
            &["--base-mass -1", "positive"],
        ),
        (
            vec![
                ur5,
                "--ee",
                "tool0",
                "--base-mass",
                "1",
                "--base-inertia",
                "1,1,3",
            ],
            &["--base-inertia 1,1,3", "triangle inequality"],
        ),
        (
            vec![
                ur5,
                "--ee",
                "tool0",
                "--base-mass",
                "1",
                "--base-inertia",
                "1,x",
            ],
            &["--base-inertia 1,x", "three finite numbers"],
        ),
        (
            vec![ur5, "--ee", "tool0", "--base-mass", "150"],
            &["--base-mass and --base-inertia go together"],
        ),
        (
            [&[ur5, "--ee", "tool0", "--base-urdf", "robots/none.urdf"][..]].concat(),
            &["--base-urdf robots/none.urdf", "no such file"],
        ),
    ];
    for (args, expect) in cases {
        let o = init(&[&args[..], &["--output", out, "--no-sim"]].concat());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        for e in expect {
            assert!(err.contains(e), "{args:?}: wanted {e:?} in: {err}");
        }
        assert!(!Path::new(out).exists(), "{args:?}: wrote a file");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scenario `launcher init` wrote runs in lock-step (four processes over iceoryx2) as in
/// `sim`, byte for byte: a 6-joint arm with continuous joints on the composed base, the PC on.
#[test]
fn a_written_scenario_in_lockstep_is_sim() {
    let _machine = beside_others();
    let scenario = "scenarios/robots/kinova.toml";
    let (sim_out, run_out, p) = (
        temp_dir("init-kinova-sim"),
        temp_dir("init-kinova-lock"),
        prefix("ik"),
    );
    let s = launcher()
        .args(["sim", scenario, "--no-figures", "--duration", "3", "--out"])
        .arg(&sim_out)
        .output()
        .unwrap();
    assert!(s.status.success(), "{}", stderr(&s));
    let mut c = launcher();
    run_args(&mut c, scenario, "lockstep", &run_out, &p);
    let r = c.args(["--duration", "3"]).output().unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    let a = std::fs::read(sim_out.join("recording.csv")).unwrap();
    let b = std::fs::read(run_out.join("recording.csv")).unwrap();
    assert!(a.len() > 100_000, "{} bytes", a.len());
    assert!(
        a == b,
        "{scenario}: the lock-step recording differs from sim's"
    );
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
    assert!(live_nodes(&p).is_empty());
    let _ = std::fs::remove_dir_all(&sim_out);
    let _ = std::fs::remove_dir_all(&run_out);
}
