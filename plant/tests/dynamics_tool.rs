//! `plant dynamics` as a user drives it: JSON lines in, JSON lines out, bad lines named.

use std::io::Write;
use std::process::{Command, Stdio};

fn run(input: &str) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_plant"))
        .args(["dynamics", "--model"])
        .arg(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/satellite_lwr.urdf"))
        .args(["--accept-nonphysical-inertia", "lwr_link_4"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn plant");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("write");
    let out = child.wait_with_output().expect("wait");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn good_lines_give_the_documented_fields() {
    let (code, out, err) = run("{}\n{\"q\":[0,0.5,0,-1,0,0.5,0],\"tau\":[1,0,0,0,0,0,0]}\n");
    assert_eq!(code, 0, "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("json"))
        .collect();
    assert_eq!(lines.len(), 2);
    let v = &lines[1];
    assert_eq!(v["H"].as_array().expect("H").len(), 169);
    assert_eq!(v["c"].as_array().expect("c").len(), 13);
    assert_eq!(v["ddq"].as_array().expect("ddq").len(), 7);
    for k in ["base_acc", "base_alpha", "ee_pos"] {
        assert_eq!(v[k].as_array().expect(k).len(), 3, "{k}");
    }
    assert_eq!(v["ee_quat"].as_array().expect("q").len(), 4);
    assert_eq!(v["momentum"].as_array().expect("m").len(), 6);
    // At rest: no kinetic energy, no momentum; a joint torque pushes the base back.
    assert_eq!(v["kinetic_energy"].as_f64(), Some(0.0));
    assert_eq!(lines[0]["H"][0].as_f64(), Some(167.43));
    assert!(v["ddq"][0].as_f64().expect("ddq0") > 0.0);
}

#[test]
fn bad_lines_are_named_and_the_rest_still_runs() {
    let (code, out, err) = run(
        "{\"q\":[1,2]}\nnot json\n{}\n{\"base_quat\":[2,0,0,0]}\n{\"tau\":[1,0,0,0,0,0,1e999]}\n",
    );
    assert_ne!(code, 0);
    assert_eq!(out.lines().count(), 1, "only the good line is answered");
    assert!(out.contains("\"line\":3"));
    assert!(err.contains("line 1: `q` has 2 entries"), "{err}");
    assert!(err.contains("line 2:"), "{err}");
    assert!(err.contains("line 4: `base_quat`"), "{err}");
    assert!(err.contains("line 5:"), "{err}");
}

/// Without the opt-in, the paper robot's link 4 is refused once, and the hint names this
/// tool's flag with the link (not the scenario key).
#[test]
fn the_nonphysical_inertia_hint_names_the_flag_once() {
    let out = Command::new(env!("CARGO_BIN_EXE_plant"))
        .args(["dynamics", "--model"])
        .arg(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/satellite_lwr.urdf"))
        .stdin(Stdio::null())
        .output()
        .expect("run plant");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert_eq!(
        err.matches("--accept-nonphysical-inertia lwr_link_4")
            .count(),
        1,
        "{err}"
    );
    assert!(!err.contains("`accept_nonphysical_inertia`"), "{err}");
    assert_eq!(err.matches("triangle inequality").count(), 1, "{err}");
}

/// `plant dynamics` with `ARGS`, one empty state line (the model's zero state) in; the answer.
fn answer(args: &[&str]) -> (i32, Option<serde_json::Value>, String) {
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut child = Command::new(env!("CARGO_BIN_EXE_plant"))
        .arg("dynamics")
        .args(args)
        .current_dir(&repo)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn plant");
    // A refused command line exits before it reads: the pipe may be closed already.
    let _ = child.stdin.take().expect("stdin").write_all(b"{}\n");
    let out = child.wait_with_output().expect("wait");
    let line = String::from_utf8_lossy(&out.stdout)
        .lines()
        .next()
        .map(str::to_owned);
    (
        out.status.code().unwrap_or(-1),
        line.map(|l| serde_json::from_str(&l).expect("json")),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// An arm mounted on a rigid-body base from the flags is the model the library composes (the
/// scenario's `[mount]`): the same mass matrix; a locked joint is no joint.
#[test]
fn a_mounted_arm_and_locked_joints_load_as_a_scenario_composes_them() {
    let (code, v, err) = answer(&[
        "--model",
        "robots/public/ur5/ur5_robot.urdf",
        "--ee-link",
        "tool0",
        "--base-mass",
        "150",
        "--base-inertia",
        "38,20,23",
        "--mount-xyz",
        "0,0,0.5",
    ]);
    assert_eq!(code, 0, "{err}");
    let v = v.expect("an answer");
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let m = model::Model::from_composition(
        &model::BaseSpec::Body {
            mass_kg: 150.0,
            inertia_kgm2: [38.0, 0.0, 0.0, 20.0, 0.0, 23.0],
            com_m: [0.0; 3],
        },
        &repo.join("robots/public/ur5/ur5_robot.urdf"),
        &model::MountPose {
            xyz_m: [0.0, 0.0, 0.5],
            rpy_rad: [0.0; 3],
        },
        &model::ModelOptions {
            ee_link: Some("tool0".into()),
            ..Default::default()
        },
    )
    .expect("compose");
    let nv = 6 + m.nj();
    let h = v["H"].as_array().expect("H");
    assert_eq!(h.len(), nv * nv);
    // Total mass on the diagonal's first entry: the base and every link of the arm.
    let total: f64 = m.bodies.iter().map(|b| b.inertia.mass).sum();
    assert!(
        (h[0].as_f64().expect("H00") - total).abs() < 1e-9 * total,
        "{}",
        h[0]
    );
    assert!(total > 150.0 + 10.0, "the arm's links count: {total}");

    let panda = [
        "--model",
        "robots/public/panda/panda.urdf",
        "--ee-link",
        "panda_hand",
    ];
    let (code, v, err) = answer(&panda);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v.expect("answer")["ddq"].as_array().expect("ddq").len(), 9);
    let mut locked = panda.to_vec();
    locked.extend([
        "--lock-joint",
        "panda_finger_joint1",
        "--lock-joint",
        "panda_finger_joint2",
    ]);
    let (code, v, err) = answer(&locked);
    assert_eq!(code, 0, "{err}");
    assert_eq!(v.expect("answer")["ddq"].as_array().expect("ddq").len(), 7);
}

#[test]
fn a_mount_without_a_base_is_refused_naming_the_flags() {
    let (code, v, err) = answer(&[
        "--model",
        "robots/public/ur5/ur5_robot.urdf",
        "--mount-xyz",
        "0,0,0.5",
    ]);
    assert_ne!(code, 0);
    assert!(v.is_none());
    assert!(
        err.contains("--mount-xyz") && err.contains("--base-mass"),
        "{err}"
    );
    let (code, _, err) = answer(&[
        "--model",
        "robots/public/ur5/ur5_robot.urdf",
        "--base-mass",
        "150",
        "--base-inertia",
        "38,20",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("--base-inertia"), "{err}");
}
