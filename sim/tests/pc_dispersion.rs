//! A seeded dispersion campaign of the PC within its limit (issue 31), 200 runs each of
//! `paper_passivity` and `tracking_approach_passivity`, scenario copies made by the test
//! itself: base mass and principal inertias x U(0.9, 1.1) (redrawn until the inertia is one a
//! rigid body can have), each initial error component x U(0.5, 1.5), q(0) + N(0, 0.02) rad per
//! joint, `T_b` U(0.4, 0.6) s (whole milliseconds), every base link delayed U(0, 20) ms
//! (whole microseconds) with 1 % loss (`--impair base:...`), the channel seed drawn too. The
//! scenario copies are made in memory and validated as files are; each one's robot is written
//! to a temporary directory (the dispersed base mass and inertia). No
//! run may diverge or have a PC peak above the actuator range of `pc_robustness.rs`
//! (200 N, 100 N m); the share converged is printed with its Wilson 95 % interval.
//!
//! Ignored in the suite for its length; `.ci/run` runs it from the suite's build
//! (`cargo test --all-features --test pc_dispersion -- --ignored --nocapture`), the runs of a
//! campaign spread over the host's CPUs.

use scenario::{ScenarioFile, Setup};
use sim::Verdict;
use std::path::{Path, PathBuf};

const RUNS: usize = 200;
const FORCE_RANGE_N: f64 = 200.0;
const TORQUE_RANGE_NM: f64 = 100.0;

/// SplitMix64: small, seeded, the same on every host.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// U[0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// N(0, 1), Box-Muller.
    fn normal(&mut self) -> f64 {
        let u = 1.0 - self.unit();
        let v = self.unit();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The robot with the base's mass and principal inertias scaled, written to `dir`.
fn dispersed_robot(rng: &mut Rng, dir: &Path, i: usize) -> PathBuf {
    let text = std::fs::read_to_string(root().join("robots/satellite_lwr.urdf")).expect("urdf");
    let mass = 150.0 * rng.uniform(0.9, 1.1);
    let inertia = loop {
        let [a, b, c] = [38.0, 20.0, 23.0].map(|x| x * rng.uniform(0.9, 1.1));
        if a <= b + c && b <= a + c && c <= a + b {
            break [a, b, c];
        }
    };
    let old_mass = r#"<mass value="150.0"/>"#;
    let old_inertia = r#"<inertia ixx="38.0" ixy="0" ixz="0" iyy="20.0" iyz="0" izz="23.0"/>"#;
    assert!(text.contains(old_mass) && text.contains(old_inertia));
    let text = text
        .replacen(old_mass, &format!(r#"<mass value="{mass}"/>"#), 1)
        .replacen(
            old_inertia,
            &format!(
                r#"<inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/>"#,
                inertia[0], inertia[1], inertia[2]
            ),
            1,
        );
    let path = dir.join(format!("robot_{i}.urdf"));
    std::fs::write(&path, text).expect("write urdf");
    path
}

/// A dispersed copy of scenario `name` and what was drawn for it.
fn dispersed(name: &str, rng: &mut Rng, dir: &Path, i: usize) -> (Setup, String) {
    let path = root().join(format!("scenarios/{name}.toml"));
    let text = std::fs::read_to_string(&path).expect("read");
    let mut f = ScenarioFile::parse(&text, &path).expect("parse");
    f.robot = dispersed_robot(rng, dir, i);
    let ini = &mut f.initial;
    for v in [
        &mut ini.base_pos_error_m,
        &mut ini.base_rot_error_rad,
        &mut ini.ee_pos_error_m,
        &mut ini.ee_rot_error_rad,
    ] {
        for x in v.iter_mut() {
            *x *= rng.uniform(0.5, 1.5);
        }
    }
    for q in ini.q_rad.iter_mut() {
        *q += 0.02 * rng.normal();
    }
    f.t_b_s = (rng.uniform(0.4, 0.6) * 1e3).round() * 1e-3;
    let delay = (rng.uniform(0.0, 0.02) * 1e6).round() * 1e-6;
    f.channels
        .apply_override(&format!("base:delay_s={delay},drop_probability=0.01"))
        .expect("impairment");
    f.channels.seed = rng.next();
    // The copy is validated as a file of its own would be (its robot the file written above);
    // the draws are printed for a run that fails.
    let drawn = format!(
        "q(0) {:?}, errors {:?} {:?} {:?} {:?}, t_b {} s, base delay {delay} s, seed {}",
        f.initial.q_rad,
        f.initial.base_pos_error_m,
        f.initial.base_rot_error_rad,
        f.initial.ee_pos_error_m,
        f.initial.ee_rot_error_rad,
        f.t_b_s,
        f.channels.seed
    );
    (
        Setup::new(f, &path).expect("dispersed scenario loads"),
        drawn,
    )
}

/// Wilson score interval, 95 %.
fn wilson(k: usize, n: usize) -> (f64, f64) {
    let (k, n, z) = (k as f64, n as f64, 1.96);
    let p = k / n;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    (centre - half, centre + half)
}

fn campaign(name: &str, seed: u64) {
    let dir = std::env::temp_dir().join(format!("pc_dispersion_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mut rng = Rng(seed);
    let start = std::time::Instant::now();
    // Drawn in order (the draws are the seed's), run on every CPU: each run is one process's
    // deterministic simulation, so the results do not depend on which thread ran it.
    let runs: Vec<(Setup, String)> = (0..RUNS)
        .map(|i| dispersed(name, &mut rng, &dir, i))
        .collect();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut results: Vec<(usize, sim::Summary)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = vec![];
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some((setup, _)) = runs.get(i) else {
                            return done;
                        };
                        done.push((i, sim::summarize(setup)));
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a run's thread"))
            .collect()
    });
    results.sort_by_key(|(i, _)| *i);
    let (mut converged, mut failures) = (0, Vec::new());
    let (mut f_hi, mut t_hi) = (0.0f64, 0.0f64);
    for (i, s) in &results {
        let drawn = &runs[*i].1;
        f_hi = f_hi.max(s.pc.peak_force);
        t_hi = t_hi.max(s.pc.peak_torque);
        if s.verdict == Verdict::Converged {
            converged += 1;
        }
        if s.verdict == Verdict::Diverged || s.stopped.is_some() || s.failure.is_some() {
            failures.push(format!(
                "run {i} ({drawn}): {:?} {:?}",
                s.verdict, s.stopped
            ));
        }
        if s.pc.peak_force > FORCE_RANGE_N || s.pc.peak_torque > TORQUE_RANGE_NM {
            failures.push(format!(
                "run {i} ({drawn}): PC peaks {} N {} N m",
                s.pc.peak_force, s.pc.peak_torque
            ));
        }
    }
    assert_eq!(results.len(), RUNS);
    let (lo, hi) = wilson(converged, RUNS);
    eprintln!(
        "{name} seed {seed}: {converged} of {RUNS} converged ({:.1} %, Wilson 95 % {:.1}-{:.1} %), \
         {} failures, PC peaks at most {f_hi:.2} N {t_hi:.2} N m, {:.1} s",
        100.0 * converged as f64 / RUNS as f64,
        100.0 * lo,
        100.0 * hi,
        failures.len(),
        start.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{name}: {failures:#?}");
}

#[test]
#[ignore = "200 runs of 15-60 s; .ci/run runs it (cargo test --all-features -- --ignored)"]
fn paper_passivity_dispersion() {
    campaign("paper_passivity", 31);
}

#[test]
#[ignore = "200 runs of 15-60 s; .ci/run runs it (cargo test --all-features -- --ignored)"]
fn tracking_approach_passivity_dispersion() {
    campaign("tracking_approach_passivity", 32);
}

#[test]
fn wilson_interval_hand_values() {
    // 200 of 200: (98.1 %, 100 %); 100 of 200: centred on 50 %.
    let (lo, hi) = wilson(200, 200);
    assert!(
        (lo - 0.98116).abs() < 1e-4 && (hi - 1.0).abs() < 1e-12,
        "{lo} {hi}"
    );
    let (lo, hi) = wilson(100, 200);
    assert!(
        (lo + hi - 1.0).abs() < 1e-12 && (hi - 0.5691).abs() < 1e-3,
        "{lo} {hi}"
    );
}
