//! Prismatic joints: the checks of `algorithms.rs` (see `shared/notes/dynamics-verification.md`)
//! on a tree that mixes them with revolute joints in every order (a prismatic joint on the base,
//! behind a revolute one, carrying one, two in a row, a general axis, a fixed joint in between),
//! and on the Franka Panda fixture, whose two fingers are prismatic. The motion subspace of a
//! prismatic joint is `[0; axis]` (`model::JointKind`).

mod common;
use common::*;
use model::{
    BaseSpec, Configuration, Data, JointKind, Model, ModelOptions, MountPose, aba, crba, ee_twist,
    jacobians, kinetic_energy, momentum, nonlinear_effects, rnea,
};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use std::path::PathBuf;

const TREE: &str = r#"<robot name="sliders">
  <link name="base"><inertial><origin xyz="0.1 0 -0.05"/><mass value="20"/>
    <inertia ixx="2" ixy="0.1" ixz="0" iyy="3" iyz="0.2" izz="4"/></inertial></link>
  <link name="a"><inertial><origin xyz="0 0.05 0.1" rpy="0.3 0 0.2"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.03" iyz="0" izz="0.01"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.02 0 0.1"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
  <link name="c"><inertial><origin xyz="0 0 0.1"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial></link>
  <link name="d"><inertial><origin xyz="0.05 0.01 0"/><mass value="0.8"/>
    <inertia ixx="0.004" ixy="0.0005" ixz="0" iyy="0.006" iyz="0" izz="0.005"/></inertial></link>
  <link name="e"/>
  <link name="f"><inertial><origin xyz="0 0 0.05"/><mass value="0.5"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/></inertial></link>
  <link name="g"><inertial><origin xyz="0 0.03 0.02"/><mass value="0.7"/>
    <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/></inertial></link>
  <joint name="pa" type="prismatic"><parent link="base"/><child link="a"/>
    <origin xyz="0.2 0 0.1" rpy="0.1 0.2 0"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
  <joint name="rb" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="pc" type="prismatic"><parent link="b"/><child link="c"/>
    <origin xyz="0.1 0 0.2"/><axis xyz="0.3 0.4 0.866"/><limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
  <joint name="pd" type="prismatic"><parent link="c"/><child link="d"/>
    <origin xyz="0 0.1 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
  <joint name="je" type="fixed"><parent link="d"/><child link="e"/>
    <origin xyz="0 0 0.2" rpy="0 1.2 0"/></joint>
  <joint name="rf" type="revolute"><parent link="e"/><child link="f"/>
    <origin xyz="0 0.1 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="pg" type="prismatic"><parent link="a"/><child link="g"/>
    <origin xyz="0.15 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
</robot>"#;

fn tree(gravity: Vector3<f64>) -> Model {
    let opts = ModelOptions {
        ee_link: Some("f".into()),
        gravity,
        ..Default::default()
    };
    Model::from_urdf_str(TREE, &opts).expect("tree loads")
}

fn public() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/public")
}

/// The paper's satellite base with the arm on its +x face (`sim/tests/any_robot.rs`).
pub fn satellite() -> (BaseSpec, MountPose) {
    (
        BaseSpec::Body {
            mass_kg: 150.0,
            inertia_kgm2: [38.0, 0.0, 0.0, 20.0, 0.0, 23.0],
            com_m: [0.0; 3],
        },
        MountPose {
            xyz_m: [0.25, 0.0, 0.0],
            rpy_rad: [0.0, std::f64::consts::FRAC_PI_2, 0.0],
        },
    )
}

fn panda(locked: &[(&str, f64)]) -> Model {
    let (base, mount) = satellite();
    let opts = ModelOptions {
        ee_link: Some("panda_hand_tcp".into()),
        gravity: Vector3::new(0.3, -0.5, -9.81),
        locked_joints: locked.iter().map(|(n, p)| (n.to_string(), *p)).collect(),
        ..Default::default()
    };
    Model::from_composition(&base, &public().join("panda/panda.urdf"), &mount, &opts)
        .expect("panda loads")
}

fn models() -> Vec<(&'static str, Model)> {
    vec![
        ("tree", tree(Vector3::zeros())),
        ("tree with gravity", tree(Vector3::new(0.0, 0.0, -9.81))),
        ("panda", panda(&[])),
    ]
}

#[test]
fn the_tree_has_its_prismatic_joints() {
    let m = tree(Vector3::zeros());
    let kinds: Vec<_> = m.bodies[1..].iter().map(|b| b.kind).collect();
    let names: Vec<_> = m.bodies[1..]
        .iter()
        .map(|b| b.joint_name.as_str())
        .collect();
    assert_eq!(names, ["pa", "rb", "pc", "pd", "rf", "pg"]);
    use JointKind::{Prismatic as P, Revolute as R};
    assert_eq!(kinds, [P, R, P, P, R, P]);
    assert_eq!(m.joint_limits[0], (-0.5, 0.5));
}

#[test]
fn aba_crba_rnea_agree_with_prismatic_joints() {
    for (name, model) in models() {
        let mut data = Data::new(&model);
        let mut rng = Rng(11);
        let nv = model.nv();
        for _ in 0..20 {
            let cfg = rng.config(&model);
            let nu = rng.vec(nv, 1.0);
            let f = rng.vec(nv, 5.0);
            let ddq = aba(&model, &mut data, &cfg, &nu, &f).clone();
            let h = crba(&model, &mut data, &cfg).clone();
            let c = nonlinear_effects(&model, &mut data, &cfg, &nu).clone();
            let expected = h.clone().cholesky().expect("H > 0").solve(&(&f - &c));
            let e = rel_err(&ddq, &expected);
            assert!(e < 1e-10, "{name}: ABA vs CRBA: {e:e}");
            let back = rnea(&model, &mut data, &cfg, &nu, &ddq).clone();
            let e = rel_err(&back, &f);
            assert!(e < 1e-10, "{name}: RNEA(ABA): {e:e}");
            // H from RNEA columns.
            let zero = DVector::zeros(nv);
            let g = rnea(&model, &mut data, &cfg, &zero, &zero).clone();
            for i in 0..nv {
                let mut ei = DVector::zeros(nv);
                ei[i] = 1.0;
                let col = rnea(&model, &mut data, &cfg, &zero, &ei) - &g;
                let err = (&col - h.column(i)).norm() / h.norm();
                assert!(err < 1e-12, "{name}: H column {i}: {err:e}");
            }
            let quad = 0.5 * nu.dot(&(&h * &nu));
            let sum = kinetic_energy(&model, &mut data, &cfg, &nu);
            assert!((quad - sum).abs() <= 1e-12 * sum, "{name}: {quad} vs {sum}");
        }
    }
}

/// With no gravity and no base wrench, joint forces are internal: momentum stays, whatever
/// they are. Checked on the rate `d/dt (H nu)` the ABA accelerations imply, by central
/// differences of the momentum along the flow.
#[test]
fn joint_forces_do_not_change_the_momentum() {
    let model = tree(Vector3::zeros());
    let mut data = Data::new(&model);
    let mut rng = Rng(12);
    for _ in 0..10 {
        let cfg = rng.config(&model);
        let nu = rng.vec(model.nv(), 1.0);
        let mut f = rng.vec(model.nv(), 5.0);
        f.rows_mut(0, 6).fill(0.0);
        let ddq = aba(&model, &mut data, &cfg, &nu, &f).clone();
        let mut at = |h: f64| {
            let mut c: Configuration = cfg.clone();
            c.integrate(&(&nu + &ddq * (0.5 * h)), h);
            momentum(&model, &mut data, &c, &(&nu + &ddq * h))
        };
        let h = 1e-5;
        let rate: Vector6<f64> = (at(h) - at(-h)) / (2.0 * h);
        let scale = at(0.0).norm();
        assert!(rate.norm() < 1e-7 * scale, "momentum rate {rate:?}");
    }
}

/// Columns of `[J_b J_m]` against central differences of the end-effector pose.
#[test]
fn jacobians_match_finite_differences_with_prismatic_joints() {
    for (name, model) in models() {
        let mut data = Data::new(&model);
        let mut rng = Rng(13);
        let nv = model.nv();
        for _ in 0..5 {
            let cfg = rng.config(&model);
            jacobians(&model, &mut data, &cfg);
            let mut j = DMatrix::zeros(6, nv);
            j.view_mut((0, 0), (6, 6)).copy_from(&data.jb);
            j.view_mut((0, 6), (6, model.nj())).copy_from(&data.jm);
            let h = 1e-6;
            for i in 0..nv {
                let mut e = DVector::zeros(nv);
                e[i] = 1.0;
                let (mut plus, mut minus) = (cfg.clone(), cfg.clone());
                plus.integrate(&e, h);
                minus.integrate(&e, -h);
                jacobians(&model, &mut data, &plus);
                let (pp, rp) = (data.ee.translation, data.ee.rotation);
                jacobians(&model, &mut data, &minus);
                let (pm, rm) = (data.ee.translation, data.ee.rotation);
                let lin = (pp - pm) / (2.0 * h);
                let dr = rp * rm.transpose();
                let ang = Vector3::new(
                    dr[(2, 1)] - dr[(1, 2)],
                    dr[(0, 2)] - dr[(2, 0)],
                    dr[(1, 0)] - dr[(0, 1)],
                ) / (4.0 * h);
                let fd = Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
                let err = (fd - j.column(i)).norm();
                assert!(err < 1e-8, "{name}: column {i}: {err:e}");
            }
            let nu = rng.vec(nv, 1.0);
            jacobians(&model, &mut data, &cfg);
            assert!((ee_twist(&data, &nu) - &j * &nu).norm() < 1e-12);
        }
    }
}

/// A prismatic joint moves its child along the axis by `q` metres and nothing else.
#[test]
fn a_prismatic_joint_translates_along_its_axis() {
    let model = tree(Vector3::zeros());
    let mut data = Data::new(&model);
    let mut cfg = Configuration::neutral(&model);
    model::forward_kinematics(&model, &mut data, &cfg);
    let before = data.o_m[1];
    cfg.q[0] = 0.3;
    model::forward_kinematics(&model, &mut data, &cfg);
    let after = data.o_m[1];
    let axis_world = before.rotation * model.bodies[1].axis;
    assert!((after.translation - before.translation - axis_world * 0.3).norm() < 1e-15);
    assert_eq!(after.rotation, before.rotation);
}

/// The Panda as its URDF says: 7 revolute joints and 2 prismatic fingers; with the fingers
/// locked, 7 joints, the fingers' mass on the hand.
#[test]
fn the_panda_loads_with_or_without_its_fingers() {
    let full = panda(&[]);
    assert_eq!(full.nj(), 9);
    assert_eq!(full.bodies[8].kind, JointKind::Prismatic);
    assert_eq!(full.bodies[8].joint_name, "panda_finger_joint1");
    assert_eq!(full.joint_limits[7], (0.0, 0.04));
    let locked = panda(&[("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0)]);
    assert_eq!(locked.nj(), 7);
    assert!((locked.total_mass() - full.total_mass()).abs() < 1e-12);
    assert!(
        locked.bodies[1..]
            .iter()
            .all(|b| b.kind == JointKind::Revolute)
    );
    // Locked at q = 0, the locked model is the full one at zero finger travel and rate.
    let (mut df, mut dl) = (Data::new(&full), Data::new(&locked));
    let mut rng = Rng(14);
    let cl = rng.config(&locked);
    let mut cf = Configuration::neutral(&full);
    cf.base_pos = cl.base_pos;
    cf.base_quat = cl.base_quat;
    cf.q.rows_mut(0, 7).copy_from(&cl.q);
    let hl = crba(&locked, &mut dl, &cl).clone();
    let hf = crba(&full, &mut df, &cf).clone();
    let err = (&hl - hf.view((0, 0), (13, 13))).norm() / hl.norm();
    assert!(err < 1e-14, "{err:e}");
}

#[test]
fn bad_locked_joints_are_named() {
    let err = |locked: &[(&str, f64)]| {
        let (base, mount) = satellite();
        let opts = ModelOptions {
            ee_link: Some("panda_hand_tcp".into()),
            locked_joints: locked.iter().map(|(n, p)| (n.to_string(), *p)).collect(),
            ..Default::default()
        };
        Model::from_composition(&base, &public().join("panda/panda.urdf"), &mount, &opts)
            .expect_err("refused")
            .to_string()
    };
    let e = err(&[("no_such_joint", 0.0)]);
    assert!(
        e.contains("panda.urdf") && e.contains("`no_such_joint`"),
        "{e}"
    );
    assert!(e.contains("no such joint"), "{e}");
    let e = err(&[("panda_hand_joint", 0.0)]);
    assert!(
        e.contains("`panda_hand_joint`") && e.contains("`fixed` joint"),
        "{e}"
    );
    let e = err(&[("panda_finger_joint1", 0.05)]);
    assert!(
        e.contains("`panda_finger_joint1`") && e.contains("outside its limits [0, 0.04]"),
        "{e}"
    );
    let e = err(&[("panda_joint1", f64::NAN)]);
    assert!(
        e.contains("`panda_joint1`") && e.contains("locked at NaN"),
        "{e}"
    );
}
