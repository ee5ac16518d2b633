//! The delay margin of the passivity controller: the smallest delay on the base controller's
//! links (with 1 % losses) at which `paper_passivity` (the PC that converges) no longer converges, searched on a 10 ms
//! grid. In-process: the lock-step processes record exactly what this simulation records, with
//! impairments too (`tests/multiprocess.rs`), and the lock-step runs at 0, 10, 50 and
//! 100 ms are in `tests/impairments.rs`.

use scenario::{BASE_LINKS, ScenarioFile, Setup};
use sim::{Summary, Verdict};
use std::path::PathBuf;

fn run(delay_s: f64, pc: bool) -> Summary {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(if pc {
        "../scenarios/paper_passivity.toml"
    } else {
        "../scenarios/paper_passivity_printed.toml"
    });
    let text = std::fs::read_to_string(&path).expect("read");
    let mut file = ScenarioFile::parse(&text, &path).expect("parse");
    file.passivity.enabled = pc;
    for link in BASE_LINKS {
        let imp = file.channels.by_name_mut(link).expect("channel");
        imp.delay_s = delay_s;
        imp.drop_probability = 0.01;
    }
    sim::summarize(&Setup::new(file, &path).expect("valid"))
}

#[test]
fn delay_margin_of_the_passivity_controller() {
    // Two at a time (two cores), upwards until the first delay that does not converge.
    let mut margin = None;
    let mut verdicts = Vec::new();
    let grid: Vec<u32> = (0..=20).map(|i| i * 10).collect();
    'search: for pair in grid.chunks(2) {
        let runs: Vec<_> = pair
            .iter()
            .map(|&ms| std::thread::spawn(move || (ms, run(f64::from(ms) * 1e-3, true))))
            .collect();
        for h in runs {
            let (ms, s) = h.join().expect("thread");
            verdicts.push((ms, s.verdict));
            if s.verdict != Verdict::Converged && margin.is_none() {
                margin = Some(ms);
            }
        }
        if margin.is_some() {
            break 'search;
        }
    }
    let margin = margin.expect("some delay up to 200 ms stops convergence");
    eprintln!("verdicts with the PC, base links delayed, 1 % losses: {verdicts:?}");
    eprintln!(
        "DELAY MARGIN: paper_passivity converges with base-link delays up to {} ms; from {margin} ms on it does not",
        margin - 10
    );
    // What README states: it converges with up to 120 ms on every base link (1 % losses);
    // the first delay on the 10 ms grid that does not converge is 130 ms (90 and 100 ms before
    // the damping limit and the plant-reported base wrench, README "The damping limit").
    assert!((100..=200).contains(&margin), "margin {margin} ms");
    // Far beyond the margin it does not converge either. Bounded or diverged is not a
    // property of the loop there: between 150 and 220 ms some delays diverge late (24-44 s)
    // and others stay bounded over 60 s, and a change in the last bit of the controllers'
    // quaternion conversion turned 190 and 200 ms from bounded into diverged (README).
    let beyond = run(0.200, true);
    assert_ne!(beyond.verdict, Verdict::Converged);
}

/// Without the PC the same links behave differently from what one may expect: a delay of a
/// few tens of ms *stabilises* the slow loop, because the base damping sits at the stability
/// limit of a PD held over `T_b` (`k_D T_b / m = 2`, README "The three regimes"), and a delay
/// `d = eps T_b` turns the sampled damper `v+ = (1 - a) v` into
/// `z^2 - (1 - a (1 - eps)) z + a eps = 0`, whose roots lie inside the unit circle for
/// `a = 2` and small `eps > 0`. At 100 ms the coupling wins again and the loop diverges.
#[test]
fn without_the_pc_small_delays_detune_the_marginal_base_loop() {
    let at = |ms: u32| std::thread::spawn(move || run(f64::from(ms) * 1e-3, false).verdict);
    let (d0, d10) = (at(0), at(10));
    assert_eq!(d0.join().expect("0"), Verdict::Diverged);
    assert_eq!(d10.join().expect("10"), Verdict::Converged);
    let (d50, d100) = (at(50), at(100));
    assert_eq!(d50.join().expect("50"), Verdict::Converged);
    assert_eq!(d100.join().expect("100"), Verdict::Diverged);
}
