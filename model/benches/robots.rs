//! The robots the size benches run on (shared by `model/benches/dynamics.rs` and
//! `plant/benches/step.rs`): generated serial chains of 6, 7, 14 and 28 joints on the paper's
//! satellite, and every robot of `robots/` (the paper's satellite + LWR, the public arms
//! mounted on the same satellite), with one reproducible state each.
#![allow(dead_code)]

use criterion::Bencher;
use model::{BaseSpec, Configuration, Model, ModelOptions, MountPose};
use nalgebra::{DVector, UnitQuaternion, Vector3};
use std::cell::RefCell;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

/// Joint counts of the generated chains.
pub const CHAIN_SIZES: [usize; 4] = [6, 7, 14, 28];

pub struct BenchRobot {
    pub name: String,
    pub model: Model,
}

/// A serial chain of `n` revolute joints on a 150 kg floating base: links 0.2 m long along
/// their z, axes cycling z, y, x, masses from 3 kg down to 0.5 kg, inertias of a slender rod.
pub fn chain_urdf(n: usize) -> String {
    let mut s = String::from(
        r#"<robot name="chain"><link name="base"><inertial><mass value="150"/>
        <inertia ixx="38" ixy="0" ixz="0" iyy="20" iyz="0" izz="23"/></inertial></link>"#,
    );
    let axes = ["0 0 1", "0 1 0", "1 0 0"];
    for i in 1..=n {
        let m = 3.0 - 2.5 * (i - 1) as f64 / (n.max(2) - 1) as f64;
        let (l, r) = (0.2, 0.04);
        let ixx = m * (3.0 * r * r + l * l) / 12.0;
        let izz = m * r * r / 2.0;
        let parent = if i == 1 {
            "base".to_string()
        } else {
            format!("l{}", i - 1)
        };
        let z = if i == 1 { 0.3 } else { l };
        write!(
            s,
            r#"<link name="l{i}"><inertial><origin xyz="0 0 0.1"/><mass value="{m}"/>
            <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{ixx}" iyz="0" izz="{izz}"/></inertial></link>
            <joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>
            <origin xyz="0 0 {z}"/><axis xyz="{axis}"/><limit lower="-3" upper="3" effort="100" velocity="2"/></joint>"#,
            axis = axes[(i - 1) % 3]
        )
        .expect("write to a String");
    }
    s.push_str("</robot>");
    s
}

fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

/// The public arm at `urdf` (under `robots/public`) on the paper's satellite, its +x face.
fn mounted(urdf: &str, ee: &str, locked: &[&str]) -> Model {
    let base = BaseSpec::Body {
        mass_kg: 150.0,
        inertia_kgm2: [38.0, 0.0, 0.0, 20.0, 0.0, 23.0],
        com_m: [0.0; 3],
    };
    let mount = MountPose {
        xyz_m: [0.25, 0.0, 0.0],
        rpy_rad: [0.0, std::f64::consts::FRAC_PI_2, 0.0],
    };
    let options = ModelOptions {
        ee_link: Some(ee.to_string()),
        locked_joints: locked.iter().map(|n| (n.to_string(), 0.0)).collect(),
        ..Default::default()
    };
    Model::from_composition(
        &base,
        &robots_dir().join("public").join(urdf),
        &mount,
        &options,
    )
    .expect("fixture loads")
}

pub fn robots() -> Vec<BenchRobot> {
    let mut out: Vec<BenchRobot> = CHAIN_SIZES
        .iter()
        .map(|&n| BenchRobot {
            name: format!("chain{n}"),
            model: Model::from_urdf_str(&chain_urdf(n), &ModelOptions::default())
                .expect("chain loads"),
        })
        .collect();
    let lwr = Model::from_urdf_file(
        robots_dir().join("satellite_lwr.urdf"),
        &ModelOptions::accepting(&[model::PAPER_LINK_4]),
    )
    .expect("paper robot loads");
    let fingers = ["panda_finger_joint1", "panda_finger_joint2"];
    for (name, model) in [
        ("satellite_lwr", lwr),
        ("ur5", mounted("ur5/ur5_robot.urdf", "tool0", &[])),
        (
            "kinova",
            mounted("kinova/kinova.urdf", "j2s6s200_end_effector", &[]),
        ),
        ("xarm7", mounted("xarm7/xarm7.urdf", "link_eef", &[])),
        ("panda", mounted("panda/panda.urdf", "panda_hand_tcp", &[])),
        (
            "panda_fingers_locked",
            mounted("panda/panda.urdf", "panda_hand_tcp", &fingers),
        ),
    ] {
        out.push(BenchRobot {
            name: name.to_string(),
            model,
        });
    }
    out
}

/// A fixed state away from zero: configuration, generalized velocity, generalized force.
pub fn state(model: &Model) -> (Configuration, DVector<f64>, DVector<f64>) {
    let cfg = Configuration {
        base_pos: Vector3::new(0.1, -0.2, 0.3),
        base_quat: UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
        q: DVector::from_fn(model.nj(), |i, _| 0.4 * ((i as f64) * 1.3).sin()),
    };
    let nu = DVector::from_fn(model.nv(), |i, _| 0.01 * (i as f64 - 6.0));
    let f = DVector::from_fn(model.nv(), |i, _| 0.2 - 0.03 * i as f64);
    (cfg, nu, f)
}

/// The measured samples of one benchmark, kept so that a table can be printed from the same
/// measurements criterion reports.
#[derive(Clone, Default)]
pub struct Samples(Rc<RefCell<Vec<(u64, Duration)>>>);

impl Samples {
    /// Times `routine` as criterion asks (`iter_custom`), recording every call.
    pub fn time(&self, b: &mut Bencher, mut routine: impl FnMut()) {
        let log = self.0.clone();
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                routine();
            }
            let elapsed = start.elapsed();
            log.borrow_mut().push((iters, elapsed));
            elapsed
        });
    }

    /// How many times criterion called the routine.
    pub fn calls(&self) -> usize {
        self.0.borrow().len()
    }

    /// Mean time per call (ns) over the last `n` calls of the routine criterion made: its
    /// measurement samples (the calls before them are its warm-up).
    pub fn mean_ns(&self, n: usize) -> f64 {
        let log = self.0.borrow();
        let tail = &log[log.len().saturating_sub(n)..];
        let iters: u64 = tail.iter().map(|(i, _)| i).sum();
        let t: f64 = tail.iter().map(|(_, d)| d.as_secs_f64()).sum();
        t * 1e9 / iters as f64
    }
}

/// One row per robot: joints, ns per call, ns per joint; and for the chains the marginal ns
/// per added joint between consecutive sizes (the slope O(n) keeps flat).
pub fn table(what: &str, rows: &[(String, usize, f64)]) -> String {
    let mut s = format!(
        "| robot | joints | {what} (ns) | {what} per joint (ns) | marginal per added joint (ns) |\n|---|---|---|---|---|\n"
    );
    let mut prev: Option<(usize, f64)> = None;
    for (name, nj, ns) in rows {
        let marginal = match (name.starts_with("chain"), prev) {
            (true, Some((pn, pt))) => format!("{:.1}", (ns - pt) / (*nj - pn) as f64),
            _ => "-".to_string(),
        };
        if name.starts_with("chain") {
            prev = Some((*nj, *ns));
        }
        writeln!(
            s,
            "| {name} | {nj} | {ns:.0} | {:.1} | {marginal} |",
            ns / *nj as f64
        )
        .expect("write to a String");
    }
    s
}
