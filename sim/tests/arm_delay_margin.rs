//! The delay margin of the arm loop, measured on the nonlinear closed loop: the largest extra
//! delay on the arm's channels (`state_to_arm` plus `arm_to_plant`, split in half, on a 10 ms
//! grid) at which `paper_continuous` (the base at `T_m`, so only the arm loop is at stake)
//! still converges. In-process; lock-step runs record exactly what this simulation records
//! (`tests/multiprocess.rs`). The linearised margin is printed by `cargo run --release -p scenario --example arm_loop -- FILE`.

use scenario::{ScenarioFile, Setup};
use sim::{Summary, Verdict};
use std::path::PathBuf;

fn run(total_ms: u32) -> Summary {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_continuous.toml");
    let text = std::fs::read_to_string(&path).expect("read");
    let mut file = ScenarioFile::parse(&text, &path).expect("parse");
    let half = f64::from(total_ms) * 0.5e-3;
    for link in ["state_to_arm", "arm_to_plant"] {
        file.channels.by_name_mut(link).expect("channel").delay_s = half;
    }
    sim::summarize(&Setup::new(file, &path).expect("valid"))
}

#[test]
fn the_arm_loop_converges_with_at_least_10_ms_of_added_delay() {
    let mut verdicts = Vec::new();
    let mut margin = None;
    'search: for pair in [[10, 20], [30, 40], [50, 60]] {
        let runs: Vec<_> = pair
            .iter()
            .map(|&ms| std::thread::spawn(move || (ms, run(ms).verdict)))
            .collect();
        for h in runs {
            let (ms, v) = h.join().expect("thread");
            verdicts.push((ms, v));
            if v != Verdict::Converged && margin.is_none() {
                margin = Some(ms);
            }
        }
        if margin.is_some() {
            break 'search;
        }
    }
    eprintln!("paper_continuous, arm channels delayed (total ms): {verdicts:?}");
    let first_bad = margin.expect("a delay up to 60 ms stops convergence");
    eprintln!(
        "ARM DELAY MARGIN: converges with up to {} ms added on state_to_arm + arm_to_plant; not at {first_bad} ms",
        first_bad - 10
    );
    assert!(first_bad - 10 >= 10, "{verdicts:?}");
    // Every delay below the first failure converged (the search is monotone by construction).
    assert!(
        verdicts
            .iter()
            .filter(|(ms, _)| *ms < first_bad)
            .all(|(_, v)| *v == Verdict::Converged)
    );
}
