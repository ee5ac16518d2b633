//! The three regimes of the paper, from the scenario files users run: continuous-time control
//! converges (Fig. 2), the 2 Hz base loop diverges (Fig. 3) with a negative energy trend
//! (Fig. 7), and the passivity controller as printed (eqs. 19-22, E(0) = 0) keeps it from
//! diverging: not converged, its residual oscillation growing, with critically damped arm
//! gains (docs/scenarios.md, "The three regimes").

use scenario::{ScenarioFile, Setup};
use sim::{Summary, SummaryBuilder, Verdict};
use std::path::PathBuf;

fn scenario(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.toml"))
}

fn simulate(name: &str) -> Summary {
    simulate_with(name, |_| {})
}

fn setup_with(name: &str, change: impl FnOnce(&mut ScenarioFile)) -> Setup {
    let path = scenario(name);
    let text = std::fs::read_to_string(&path).expect("read");
    let mut file = ScenarioFile::parse(&text, &path).expect("parse");
    change(&mut file);
    Setup::new(file, &path).expect("scenario loads")
}

fn simulate_with(name: &str, change: impl FnOnce(&mut ScenarioFile)) -> Summary {
    let setup = setup_with(name, change);
    let mut b = SummaryBuilder::for_setup(&setup);
    let outcome = sim::run(&setup, |t| {
        b.add(t);
        Ok::<(), ()>(())
    })
    .expect("no sink errors");
    let s = b.finish(setup.name(), setup.verdict(), outcome.trip, 0.0);
    eprintln!("{name}: {}", serde_json::to_string(&s).unwrap_or_default());
    s
}

fn ratio(settled: Option<f64>, initial: f64) -> f64 {
    settled.expect("a complete run measures its settle window") / initial
}

#[test]
fn continuous_time_control_converges() {
    let s = simulate("paper_continuous");
    assert_eq!(s.verdict, Verdict::Converged);
    for e in [&s.base_error, &s.ee_error] {
        assert!(ratio(e.settled_pos, e.initial_pos) < 0.01);
        assert!(ratio(e.settled_rot, e.initial_rot) < 0.01);
    }
}

#[test]
fn multirate_control_diverges_and_the_port_is_active() {
    let s = simulate("paper_multirate");
    assert_eq!(s.verdict, Verdict::Diverged);
    let grew = s.base_error.max_rot / s.base_error.initial_rot;
    assert!(grew > 10.0 || s.stopped.is_some(), "errors grew {grew}x");
    // Stopped by the guard before the settle window: nothing settled was measured.
    if let Some(trip) = &s.stopped {
        assert!(s.ticks < 60_000 && trip.tick + 1 == s.ticks, "{s:?}");
        for e in [&s.base_error, &s.ee_error] {
            assert_eq!((e.settled_pos, e.settled_rot), (None, None));
        }
    }
    // Fig. 7: the observed energy trends down, far below zero.
    assert!(
        s.energy.trend_j_per_s < 0.0,
        "trend {}",
        s.energy.trend_j_per_s
    );
    assert!(s.energy.min_per_dof.iter().any(|&e| e < -100.0));
    assert_eq!(s.pc.peak_force, 0.0, "PC off");
}

#[test]
fn passivity_controller_as_printed_keeps_the_loop_from_diverging_but_the_error_grows() {
    let s = simulate("paper_passivity_printed");
    assert!(s.stopped.is_none());
    // The end of the last period: 60 000 periods of 1 ms.
    assert!((s.simulated_s - 60.0).abs() < 1e-9, "{}", s.simulated_s);
    // Not diverged, not converged: the base rotation's 1 Hz oscillation grows (its envelope
    // over 30-60 s by far more than the verdict's threshold per 100 s).
    assert_eq!(s.verdict, Verdict::Growing);
    let g = s.growth.per_100s.expect("judged");
    assert!(g > 10.0 * sim::GROWING_PER_100S, "growth {g} per 100 s");
    // Bounded well below the initial error (what is left is a slow base oscillation of a few
    // per cent), where without the PC the same loop diverges within 24 s (test above).
    for e in [&s.base_error, &s.ee_error] {
        assert!(ratio(e.settled_pos, e.initial_pos) < 0.1);
        assert!(ratio(e.settled_rot, e.initial_rot) < 0.1);
    }
    // Passive: E(0) = 0 and the observed energy never goes below it by more than the one
    // period that the controller needs to react (a few mJ).
    let e_min = s
        .energy
        .min_per_dof
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    assert!(e_min > -0.01, "E_obs min {e_min} J");
    assert!(s.pc.peak_force > 0.0 && s.pc.peak_torque > 0.0);
}

/// A run shorter than its settle window is not judged on its errors: nothing settled was
/// measured (the window would hold the initial error).
#[test]
fn a_run_shorter_than_its_settle_window_is_too_short_to_judge() {
    let s = simulate_with("paper_passivity", |f| f.duration_s = 1.0);
    assert_eq!(s.verdict, Verdict::TooShort);
    for e in [&s.base_error, &s.ee_error] {
        assert_eq!((e.settled_pos, e.settled_rot), (None, None));
    }
    assert_eq!(s.growth.per_100s, None);
    assert!((s.simulated_s - 1.0).abs() < 1e-9);
}

/// The main job: the PC with the exact observer and the spring budget (README, "Energy budget")
/// converges, where the same loop without the PC diverges and with eqs. (19)-(21) as printed
/// it stays bounded (the tests above).
#[test]
fn passivity_controller_with_the_energy_budget_converges() {
    let s = simulate("paper_passivity");
    assert!(s.stopped.is_none());
    assert!((s.simulated_s - 60.0).abs() < 1e-9, "{}", s.simulated_s);
    assert_eq!(s.verdict, Verdict::Converged);
    for e in [&s.base_error, &s.ee_error] {
        assert!(ratio(e.settled_pos, e.initial_pos) < 0.01);
        assert!(ratio(e.settled_rot, e.initial_rot) < 0.01);
    }
    assert!(s.pc.peak_force > 0.0 && s.pc.peak_torque > 0.0);
}

/// Eq. (22) as printed: the PC force joins the base command at the base controller's rate and
/// is held for T_b. It does not stabilise; at the fast rate it does (the test above).
#[test]
fn passivity_controller_at_the_slow_rate_does_not_stabilise() {
    let s = simulate_with("paper_passivity_printed", |f| {
        f.passivity.application = passivity::PcApplication::SlowRate;
    });
    assert_eq!(s.verdict, Verdict::Diverged);
}

/// Eq. (22) adds the PC wrench to `F_b` once, at either rate: every recorded period's base
/// wrench is `F_b` plus the PC wrench the plant reports as applied, and at the slow rate that
/// is the one the base controller sampled. (Before `messages::base_actuation`, the plant added
/// the sampled PC wrench twice at the slow rate.)
#[test]
fn the_pc_wrench_joins_the_base_wrench_once_at_either_rate() {
    for application in [
        passivity::PcApplication::SlowRate,
        passivity::PcApplication::FastRate,
    ] {
        let setup = setup_with("paper_passivity_printed", |f| {
            f.passivity.application = application;
            f.duration_s = 2.0;
        });
        let (mut checked, mut active) = (0u64, 0u64);
        sim::run(&setup, |t| {
            // The base command and PC wrench held over the period that starts at this state.
            for i in 0..6 {
                assert_eq!(
                    t.base_wrench[i],
                    t.base.f_b[i] + t.pc_applied[i],
                    "{application:?} tick {} dof {i}",
                    t.state.tick
                );
            }
            if application == passivity::PcApplication::SlowRate {
                assert_eq!(t.pc_applied, t.base.f_pc, "tick {}", t.state.tick);
            }
            checked += 1;
            active += u64::from(t.pc_applied.iter().any(|&f| f != 0.0));
            Ok::<(), ()>(())
        })
        .expect("no sink errors");
        eprintln!("{application:?}: {checked} periods checked, PC active in {active}");
        assert!(checked >= 500, "{application:?}: {checked} periods");
        assert!(active > 0, "{application:?}: the PC never acted");
    }
}
