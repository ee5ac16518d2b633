//! Robots other than the paper's LWR run through the same simulation: the public arms of
//! `robots/public/` (6 and 7 joints, revolute and continuous) mounted on the paper's satellite
//! base with `[mount]`, one second each with the PC on. The recording has one column per
//! joint, and the run neither trips the guard nor leaves the joints it does not have.

use scenario::{ScenarioFile, Setup};
use sim::CsvRecorder;
use std::path::{Path, PathBuf};

fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/public")
}

/// A scenario for `arm` (absolute path) with end effector `ee` and start pose `q`: the paper
/// satellite (150 kg, diag(38, 20, 23) kg m^2), the arm on its +x face, the paper's gains.
fn scenario(arm: &Path, ee: &str, q: &[f64]) -> String {
    format!(
        r#"name = "any_robot"
robot = "{arm}"
ee_link = "{ee}"
duration_s = 1.0
t_m_s = 0.001
t_b_s = 0.5

[mount]
base_mass_kg = 150.0
base_inertia_kgm2 = [38.0, 0.0, 0.0, 20.0, 0.0, 23.0]
xyz_m = [0.25, 0.0, 0.0]
rpy_rad = [0.0, 1.5707963267948966, 0.0]

[initial]
q_rad = {q:?}
base_pos_error_m = [0.05, 0.02, -0.02]
base_rot_error_rad = [0.05, -0.02, 0.02]
ee_pos_error_m = [0.05, -0.02, 0.02]
ee_rot_error_rad = [0.02, 0.05, -0.02]

[arm]
kp = [200.0, 200.0, 200.0, 10.0, 10.0, 10.0]
damping_ratio = 1.0

[base]
kp = [500.0, 500.0, 500.0, 100.0, 100.0, 100.0]
kd = [600.0, 600.0, 600.0, 152.0, 80.0, 92.0]

[passivity]
enabled = true
sampling = "exact"
budget = "spring"
deficit = "threshold"

[record]
mcap = false
"#,
        arm = arm.display()
    )
}

fn setup(text: &str) -> Result<Setup, scenario::ScenarioError> {
    let path = robots().join("any_robot.toml");
    let file = ScenarioFile::parse(text, &path)?;
    Setup::new(file, &path)
}

#[test]
fn public_arms_on_the_satellite_run_with_their_own_joint_count() {
    let arms: [(&str, &str, &[f64]); 3] = [
        (
            "ur5/ur5_robot.urdf",
            "tool0",
            &[0.0, -1.2, 1.2, -1.5, -1.5, 0.0],
        ),
        (
            "kinova/kinova.urdf",
            "j2s6s200_end_effector",
            &[0.0, 2.9, 1.3, -2.07, 1.4, 0.0],
        ),
        (
            "xarm7/xarm7.urdf",
            "link_eef",
            &[0.0, -0.5, 0.0, 0.8, 0.0, 1.0, 0.0],
        ),
    ];
    for (urdf, ee, q) in arms {
        let setup =
            setup(&scenario(&robots().join(urdf), ee, q)).unwrap_or_else(|e| panic!("{urdf}: {e}"));
        let nj = setup.model().nj();
        assert_eq!(nj, q.len(), "{urdf}");
        let mut rec = CsvRecorder::new(Vec::new(), 100, nj).expect("header");
        let outcome = sim::run(&setup, |t| {
            assert_eq!(t.state.joints(), nj);
            assert_eq!(t.arm.joints(), nj);
            // Slots past the robot's joints stay empty.
            assert!(
                t.state.q[nj..]
                    .iter()
                    .chain(&t.arm.tau[nj..])
                    .all(|x| *x == 0.0)
            );
            rec.record(t)
        })
        .expect("run");
        assert!(outcome.trip.is_none(), "{urdf}: {:?}", outcome.trip);
        assert_eq!(outcome.ticks, 1000, "{urdf}");
        let csv = String::from_utf8(rec.finish().expect("flush")).expect("utf8");
        let header = csv.lines().next().expect("header");
        assert!(header.contains(&format!("q_{nj}_rad")), "{urdf}");
        assert!(!header.contains(&format!("q_{}_rad", nj + 1)), "{urdf}");
    }
}

#[test]
fn a_start_pose_of_the_wrong_length_names_the_key_and_the_count() {
    let text = scenario(
        &robots().join("ur5/ur5_robot.urdf"),
        "tool0",
        &[0.0, -1.2, 1.2, -1.5, -1.5, 0.0, 0.0],
    );
    let Err(err) = setup(&text) else {
        panic!("accepted")
    };
    let err = err.to_string();
    assert!(err.contains("initial.q_rad"), "{err}");
    assert!(err.contains("has 7 entries; the robot has 6"), "{err}");
}

#[test]
fn the_panda_loads_with_its_prismatic_fingers_as_joints() {
    // 7 revolute joints and the two prismatic fingers, in the file's order (model/tests/prismatic.rs
    // checks their dynamics; this only that a scenario loads the robot).
    let text = scenario(&robots().join("panda/panda.urdf"), "panda_hand", &[0.0; 9]);
    let setup = setup(&text).unwrap_or_else(|e| panic!("{e}"));
    let model = setup.model();
    assert_eq!(model.nj(), 9);
    assert_eq!(model.bodies[8].joint_name, "panda_finger_joint1");
    assert_eq!(model.bodies[8].kind, model::JointKind::Prismatic);
}

/// The Panda scenario with `locked_joints = [the two fingers]`: a 7-joint arm (the fingers'
/// mass on the hand), one simulated second with the PC on, as the other arms above.
#[test]
fn the_panda_with_its_fingers_locked_runs_as_a_seven_joint_arm() {
    let q = [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8];
    let text = scenario(&robots().join("panda/panda.urdf"), "panda_hand_tcp", &q).replace(
        "ee_link = ",
        "locked_joints = [\"panda_finger_joint1\", \"panda_finger_joint2\"]\nee_link = ",
    );
    let panda = setup(&text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(panda.model().nj(), 7);
    let outcome = sim::run(&panda, |t| {
        assert_eq!(t.state.joints(), 7);
        Ok::<(), std::convert::Infallible>(())
    })
    .expect("run");
    assert!(outcome.trip.is_none(), "{:?}", outcome.trip);
    assert_eq!(outcome.ticks, 1000);
    // A name that is not a joint of the file is refused naming the file and the joint.
    let bad = text.replace("panda_finger_joint2", "panda_finger_joint3");
    let Err(err) = setup(&bad) else {
        panic!("accepted")
    };
    let err = err.to_string();
    assert!(
        err.contains("panda.urdf") && err.contains("`panda_finger_joint3`"),
        "{err}"
    );
}
