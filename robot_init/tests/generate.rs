//! `robot_init::generate` on the repository's robots: the paper's LWR gets the paper
//! scenario's base gains back, a public arm's start pose is inside its limits and the same on
//! every call, and the file written loads as a scenario.
#![allow(clippy::unwrap_used)]

use robot_init::{
    ArmFrequencies, BaseInput, InitRequest, MountPose, Regime, RobotSource, generate, start_pose,
};
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("robot-init-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn request(source: RobotSource, output: PathBuf) -> InitRequest {
    InitRequest {
        source,
        output,
        force: false,
        absolute_paths: false,
        t_m_s: 0.001,
        t_b_s: 0.5,
        regime: Regime::MultiRatePc,
        wn: ArmFrequencies::default(),
        duration_s: 60.0,
        command_line: "test".into(),
    }
}

#[test]
fn the_paper_robot_gets_the_paper_base_gains() {
    let dir = temp("lwr");
    let made = generate(&request(
        RobotSource {
            urdf: repo().join("robots/satellite_lwr.urdf"),
            ee_link: "lwr_ee".into(),
            base: BaseInput::InUrdf,
            mount: MountPose::default(),
            accept_nonphysical_inertia: vec!["lwr_link_4".into()],
            locked_joints: vec![],
        },
        dir.join("lwr.toml"),
    ))
    .unwrap();
    let setup = scenario::Setup::load(&made.path).unwrap();
    let file = setup.file();
    assert_eq!(file.base.kp, [500.0, 500.0, 500.0, 100.0, 100.0, 100.0]);
    assert_eq!(file.base.kd, [600.0, 600.0, 600.0, 152.0, 80.0, 92.0]);
    assert!(file.mount.is_none());
    assert!(file.passivity.enabled);
    // The path rule: `robot` relative to the scenario's folder, resolving to the URDF.
    assert!(file.robot.is_relative());
    assert_eq!(
        dir.join(&file.robot).canonicalize().unwrap(),
        repo()
            .join("robots/satellite_lwr.urdf")
            .canonicalize()
            .unwrap()
    );
    // The margin is in the header, as the analysis found it.
    let text = std::fs::read_to_string(&made.path).unwrap();
    let m = made.analysis.margin_base_controlled.unwrap();
    assert!(
        text.contains(&format!("base under its PD at T_m: {m} periods")),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_start_pose_is_inside_the_limits_and_the_same_every_time() {
    for (urdf, ee) in [
        ("robots/public/kinova/kinova.urdf", "j2s6s200_end_effector"),
        ("robots/public/ur5/ur5_robot.urdf", "tool0"),
    ] {
        let source = RobotSource {
            urdf: repo().join(urdf),
            ee_link: ee.into(),
            base: BaseInput::Body {
                mass_kg: 150.0,
                inertia_kgm2: [38.0, 20.0, 23.0],
                com_m: [0.0; 3],
            },
            mount: MountPose {
                xyz_m: [0.25, 0.0, 0.0],
                rpy_rad: [0.0, std::f64::consts::FRAC_PI_2, 0.0],
            },
            accept_nonphysical_inertia: vec![],
            locked_joints: vec![],
        };
        let model = source.load().unwrap();
        let a = start_pose(&model);
        let b = start_pose(&model);
        assert_eq!(a, b, "{urdf}");
        for (j, (q, (lo, hi))) in a.q_rad.iter().zip(&model.joint_limits).enumerate() {
            assert!(
                q > lo && q < hi,
                "{urdf}: joint {j}: {q} outside [{lo}, {hi}]"
            );
        }
        for (q, (lo, hi)) in a.q_rad.iter().zip(&a.bounds) {
            assert!(q >= lo && q <= hi);
        }
        // The refinement only ever improves on the best sample; both well away from zero.
        assert!(a.manipulability >= a.sampled_manipulability);
        assert!(
            a.sampled_manipulability > 0.01,
            "{urdf}: {}",
            a.sampled_manipulability
        );
    }
}

#[test]
fn an_existing_file_is_kept_without_force() {
    let dir = temp("exists");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("x.toml");
    std::fs::write(&out, "keep").unwrap();
    let e = generate(&request(
        RobotSource {
            urdf: repo().join("robots/public/ur5/ur5_robot.urdf"),
            ee_link: "tool0".into(),
            base: BaseInput::InUrdf,
            mount: MountPose::default(),
            accept_nonphysical_inertia: vec![],
            locked_joints: vec![],
        },
        out.clone(),
    ))
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("--output "), "{e}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep");
    let _ = std::fs::remove_dir_all(&dir);
}
