//! The model's dynamics equal Pinocchio's on every robot of `robots/`: the paper's satellite +
//! LWR and the four public arms on the paper's satellite base (the Panda with its prismatic
//! fingers as joints, and with them locked). The reference numbers are Pinocchio 4.1's, made by
//! `model/tests/reference/pinocchio_reference.py` (which says how each robot is built and how
//! Pinocchio's free-flyer conventions map to ours) and committed beside it.
//!
//! Compared on 10 random states per robot (half with gravity): the mass matrix (CRBA), the
//! inverse dynamics (RNEA) at a random acceleration, the forward dynamics (ABA) for a random
//! generalized force, the end-effector Jacobian `[J_b J_m]` of eq. (2) (world frame, velocity of
//! the end-effector frame origin) and the end-effector pose.
//!
//! The norm: each quantity is cut into its base and joint parts, and each part must satisfy
//! `||ours - reference||_2 / ||reference||_2 <= 1e-10` (Euclidean norm of all its entries, the
//! Frobenius norm for a matrix): for `H` the blocks base-base, base-joint and joint-joint; for
//! RNEA's force and ABA's acceleration the base six and the joint entries; for the Jacobian
//! `J_b` and `J_m`; the end-effector position and rotation matrix each as a whole. Cutting by
//! parts keeps the light links visible: in one norm over all of `H` the 150 kg base would hide
//! a wrong 15 g finger.
//!
//! That the comparison can fail is checked in the test itself: the same robot with the inertia
//! of its last body scaled by `1 + 1e-6` must exceed the tolerance.

use model::{
    BaseSpec, Configuration, Data, Model, ModelOptions, MountPose, aba, crba, jacobians, rnea,
};
use nalgebra::{DMatrix, DVector, Quaternion, UnitQuaternion, Vector3};
use serde_json::Value;
use std::path::{Path, PathBuf};

const TOL: f64 = 1e-10;
const CASES: [&str; 6] = [
    "satellite_lwr",
    "ur5",
    "kinova",
    "xarm7",
    "panda",
    "panda_fingers_locked",
];

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn numbers(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("`{key}` is not an array"))
        .iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("`{key}`: not a number"))
        })
        .collect()
}

fn strings(v: &Value, key: &str) -> Vec<String> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("`{key}` is not an array"))
        .iter()
        .map(|x| x.as_str().expect("a string").to_string())
        .collect()
}

fn array3(v: &[f64]) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

/// The robot of a reference file, built as the script says.
fn load(case: &Value, gravity: Vector3<f64>) -> Model {
    let urdf = repo().join(case["urdf"].as_str().expect("urdf"));
    let options = ModelOptions {
        ee_link: Some(case["ee_link"].as_str().expect("ee_link").to_string()),
        gravity,
        accept_nonphysical_inertia: Vec::new(),
        locked_joints: strings(case, "locked_joints")
            .into_iter()
            .map(|n| (n, 0.0))
            .collect(),
    };
    if case["mounted_on_satellite"].as_bool().expect("mounted") {
        let base = &case["base"];
        let inertia = numbers(base, "inertia");
        let spec = BaseSpec::Body {
            mass_kg: base["mass"].as_f64().expect("mass"),
            inertia_kgm2: [
                inertia[0], inertia[1], inertia[2], inertia[3], inertia[4], inertia[5],
            ],
            com_m: array3(&numbers(base, "com")),
        };
        let mount = MountPose {
            xyz_m: array3(&numbers(&case["mount"], "xyz_m")),
            rpy_rad: array3(&numbers(&case["mount"], "rpy_rad")),
        };
        Model::from_composition(&spec, &urdf, &mount, &options)
    } else {
        // The LWR file's link 4 has the paper's Table I inertia (README, "Scenario files").
        let options = ModelOptions {
            accept_nonphysical_inertia: vec![model::PAPER_LINK_4.to_string()],
            ..options
        };
        Model::from_urdf_file(&urdf, &options)
    }
    .unwrap_or_else(|e| panic!("{e}"))
}

/// `||a - b|| / ||b||` (0 when both are zero).
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
    let n: f64 = b.iter().map(|y| y * y).sum::<f64>();
    if n == 0.0 { d.sqrt() } else { (d / n).sqrt() }
}

fn block(m: &DMatrix<f64>, r: std::ops::Range<usize>, c: std::ops::Range<usize>) -> Vec<f64> {
    let mut out = Vec::new();
    for i in r {
        for j in c.clone() {
            out.push(m[(i, j)]);
        }
    }
    out
}

/// The largest of the part-wise relative errors of `model` against one case's samples, with
/// the name of the part.
fn worst_error(case: &Value, perturb: bool) -> (f64, String) {
    let mut worst = (0.0, String::new());
    let samples = case["samples"].as_array().expect("samples");
    assert!(samples.len() >= 10);
    for (k, s) in samples.iter().enumerate() {
        let mut model = load(case, Vector3::from(array3(&numbers(s, "gravity"))));
        if perturb {
            let last = model.bodies.len() - 1;
            model.bodies[last].inertia.scale(1.0 + 1e-6);
        }
        let names: Vec<&str> = model.bodies[1..]
            .iter()
            .map(|b| b.joint_name.as_str())
            .collect();
        assert_eq!(names, strings(case, "joint_names"), "joint order");
        let nv = model.nv();
        assert_eq!(Some(nv as u64), case["nv"].as_u64());
        let quat = numbers(s, "base_quat_wxyz");
        let cfg = Configuration {
            base_pos: Vector3::from(array3(&numbers(s, "base_pos"))),
            base_quat: UnitQuaternion::from_quaternion(Quaternion::new(
                quat[0], quat[1], quat[2], quat[3],
            )),
            q: DVector::from_vec(numbers(s, "q")),
        };
        let nu = DVector::from_vec(numbers(s, "nu"));
        let nu_dot = DVector::from_vec(numbers(s, "nu_dot"));
        let force = DVector::from_vec(numbers(s, "force"));
        let mut data = Data::new(&model);
        let mut check = |part: &str, ours: &[f64], reference: &[f64]| {
            let e = rel(ours, reference);
            if e > worst.0 || worst.1.is_empty() {
                worst = (e, format!("sample {k}: {part}"));
            }
        };
        let h_ref = DMatrix::from_row_slice(nv, nv, &numbers(s, "mass_matrix"));
        let h = crba(&model, &mut data, &cfg).clone();
        let (b, j) = (0..6, 6..nv);
        check(
            "H base-base",
            &block(&h, b.clone(), b.clone()),
            &block(&h_ref, b.clone(), b.clone()),
        );
        check(
            "H base-joint",
            &block(&h, b.clone(), j.clone()),
            &block(&h_ref, b.clone(), j.clone()),
        );
        check(
            "H joint-joint",
            &block(&h, j.clone(), j.clone()),
            &block(&h_ref, j.clone(), j.clone()),
        );
        let f_ref = numbers(s, "rnea");
        let f = rnea(&model, &mut data, &cfg, &nu, &nu_dot).clone();
        check("RNEA base", &f.as_slice()[..6], &f_ref[..6]);
        check("RNEA joints", &f.as_slice()[6..], &f_ref[6..]);
        let a_ref = numbers(s, "aba");
        let a = aba(&model, &mut data, &cfg, &nu, &force).clone();
        check("ABA base", &a.as_slice()[..6], &a_ref[..6]);
        check("ABA joints", &a.as_slice()[6..], &a_ref[6..]);
        jacobians(&model, &mut data, &cfg);
        let j_ref = DMatrix::from_row_slice(6, nv, &numbers(s, "ee_jacobian"));
        check(
            "J_b",
            data.jb.as_slice(),
            DMatrix::from(j_ref.columns(0, 6)).as_slice(),
        );
        check(
            "J_m",
            data.jm.as_slice(),
            DMatrix::from(j_ref.columns(6, nv - 6)).as_slice(),
        );
        check(
            "ee position",
            data.ee.translation.as_slice(),
            &numbers(s, "ee_pos"),
        );
        let r_ref = DMatrix::from_row_slice(3, 3, &numbers(s, "ee_rot"));
        check("ee rotation", data.ee.rotation.as_slice(), r_ref.as_slice());
    }
    worst
}

fn case(name: &str) -> Value {
    let path = repo().join(format!("model/tests/reference/{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_robot_equals_pinocchio() {
    let mut failures = Vec::new();
    for name in CASES {
        let c = case(name);
        let (e, part) = worst_error(&c, false);
        let (ep, part_p) = worst_error(&c, true);
        eprintln!("{name}: worst relative error {e:.1e} ({part}); perturbed {ep:.1e} ({part_p})");
        if e > TOL {
            failures.push(format!("{name}: {e:e} at {part}"));
        }
        assert!(
            ep > TOL,
            "{name}: a 1e-6 change of the last body's inertia goes unseen ({ep:e})"
        );
    }
    assert!(failures.is_empty(), "above {TOL:e}: {failures:#?}");
}
