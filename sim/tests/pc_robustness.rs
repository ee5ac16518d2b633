//! The passivity controller within its sampled limit (`[passivity] beta_limit`,
//! passivity/src/damping_limit.rs) against the perturbations that made eq. (20) as printed
//! diverge (issue 31): the PC scenarios with joint 2 or 6 of `q(0)` moved by `k · 1e-9` rad,
//! `k = ±1..±6`, and the nominal run. Every run must converge, with a PC peak within 3x of
//! the nominal run's and within the actuator range below; the spread of the PC's active
//! periods and peaks is printed (`cargo test -p sim --test pc_robustness -- --nocapture`).
//!
//! The actuator range taken: 200 N per PC force and 100 N m per PC torque (norms). The
//! regulation case's own PC peaks are 86 N and 26 N m and its base controller starts at
//! `K_P Δx(0)` = 50 N and 10 N m: twice to four times what the loop needs, and what thrusters
//! and a control-moment-gyro cluster of a 150 kg satellite can plausibly deliver; the
//! unlimited law's failures reached 2.9e6 N m.

use scenario::{ScenarioFile, Setup};
use sim::{Summary, Verdict};
use std::path::PathBuf;

/// The plausible actuator range (N, N m): see the module docs.
pub const FORCE_RANGE_N: f64 = 200.0;
pub const TORQUE_RANGE_NM: f64 = 100.0;

fn setup(name: &str, change: impl FnOnce(&mut ScenarioFile)) -> Setup {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.toml"));
    let text = std::fs::read_to_string(&path).expect("read");
    let mut file = ScenarioFile::parse(&text, &path).expect("parse");
    change(&mut file);
    Setup::new(file, &path).expect("scenario loads")
}

/// The nominal run and the 24 perturbed ones, with `beta_limit` = `limit`: (label, summary).
fn perturbed(name: &str, limit: f64) -> Vec<(String, Summary)> {
    let nominal = setup(name, |f| f.passivity.beta_limit = limit);
    let mut runs = vec![("nominal".to_string(), sim::summarize(&nominal))];
    for joint in [2usize, 6] {
        for k in (-6i32..=6).filter(|k| *k != 0) {
            let dq = f64::from(k) * 1e-9;
            let s = sim::summarize(&setup(name, |f| {
                f.passivity.beta_limit = limit;
                f.initial.q_rad[joint - 1] += dq;
            }));
            runs.push((format!("q{joint}{k:+}e-9"), s));
        }
    }
    runs
}

fn check(name: &str) {
    assert_eq!(
        setup(name, |_| {}).file().passivity.beta_limit,
        0.5,
        "{name} runs with the limit"
    );
    let runs = perturbed(name, 0.5);
    let nominal = &runs[0].1.pc;
    // The perturbations reach the run (the final errors differ from the nominal's).
    let moved = runs
        .iter()
        .filter(|(_, s)| s.base_error.final_rot != runs[0].1.base_error.final_rot)
        .count();
    assert!(
        moved >= 20,
        "{name}: only {moved} of 24 perturbed runs differ"
    );
    let (mut lo, mut hi) = (u64::MAX, 0);
    let (mut f_lo, mut f_hi, mut t_lo, mut t_hi) = (f64::MAX, 0.0f64, f64::MAX, 0.0f64);
    let mut failures = Vec::new();
    for (label, s) in &runs {
        let pc = &s.pc;
        eprintln!(
            "{name} {label}: {:?}, PC {} periods, peaks {:.3} N {:.3} N m",
            s.verdict, pc.periods_active, pc.peak_force, pc.peak_torque
        );
        lo = lo.min(pc.periods_active);
        hi = hi.max(pc.periods_active);
        (f_lo, f_hi) = (f_lo.min(pc.peak_force), f_hi.max(pc.peak_force));
        (t_lo, t_hi) = (t_lo.min(pc.peak_torque), t_hi.max(pc.peak_torque));
        if s.verdict != Verdict::Converged || s.stopped.is_some() {
            failures.push(format!("{label}: {:?}", s.verdict));
        }
        if pc.peak_force > 3.0 * nominal.peak_force.max(1e-9) && pc.peak_force > 1e-6
            || pc.peak_torque > 3.0 * nominal.peak_torque.max(1e-9) && pc.peak_torque > 1e-6
        {
            failures.push(format!(
                "{label}: PC peak {} N {} N m, nominal {} N {} N m",
                pc.peak_force, pc.peak_torque, nominal.peak_force, nominal.peak_torque
            ));
        }
        if pc.peak_force > FORCE_RANGE_N || pc.peak_torque > TORQUE_RANGE_NM {
            failures.push(format!("{label}: PC peak above the actuator range"));
        }
    }
    eprintln!(
        "{name}: 25 runs, PC active {lo}-{hi} periods, force peaks {f_lo:.3}-{f_hi:.3} N, \
         torque peaks {t_lo:.3}-{t_hi:.3} N m"
    );
    assert!(failures.is_empty(), "{name}: {failures:#?}");
}

#[test]
fn tracking_approach_survives_the_perturbations() {
    check("tracking_approach_passivity");
}

#[test]
fn paper_passivity_survives_the_perturbations() {
    check("paper_passivity");
}

#[test]
fn tracking_slew_survives_the_perturbations() {
    check("tracking_slew_passivity");
}

/// The same perturbations with eq. (20) as printed (`beta_limit = inf`) on the approach: the
/// issue's finding, that the unlimited law diverges in some of them, for comparison (printed;
/// the assertion keeps the test above meaningful: the perturbations do find the failure).
#[test]
fn the_unlimited_law_fails_some_approach_perturbations() {
    let runs = perturbed("tracking_approach_passivity", f64::INFINITY);
    let mut failed = 0;
    for (label, s) in &runs {
        eprintln!(
            "unlimited {label}: {:?}, PC {} periods, peaks {:.3e} N {:.3e} N m",
            s.verdict, s.pc.periods_active, s.pc.peak_force, s.pc.peak_torque
        );
        if s.verdict != Verdict::Converged {
            failed += 1;
        }
    }
    let active: Vec<u64> = runs.iter().map(|(_, s)| s.pc.periods_active).collect();
    eprintln!(
        "unlimited: {failed} of 25 not converged, PC active {}-{} periods",
        active.iter().min().unwrap_or(&0),
        active.iter().max().unwrap_or(&0)
    );
    assert!(
        failed >= 1,
        "eq. (20) as printed survived every perturbation"
    );
}
