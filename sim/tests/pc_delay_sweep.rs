//! Delays on the PC's own channels (`state_to_passivity`, `pc_to_plant`), both ways the same,
//! on the main job `paper_passivity`, with the damping limit (`beta_limit = 0.5`) and without
//! it (eq. 20 as printed): the table is printed (`cargo test -p sim --test pc_delay_sweep --
//! --nocapture`). The limit must not lose a delay the unlimited law converges at, and the
//! limited PC must keep the regulation case converged at 2 ms each way, where the unlimited
//! one diverges (issue 31). The limit's edge accounts for the configured delay
//! (`passivity::damping_limit::edge_gain`); measured at the commit that added this test, the
//! limited PC converged up to 50 ms each way and diverged at 100 ms, the unlimited one
//! diverged from 2 ms on (README, "The damping limit").

use scenario::{ScenarioFile, Setup};
use sim::{Summary, Verdict};
use std::path::PathBuf;

fn run(delay_s: f64, limit: f64) -> Summary {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity.toml");
    let text = std::fs::read_to_string(&path).expect("read");
    let mut f = ScenarioFile::parse(&text, &path).expect("parse");
    f.passivity.beta_limit = limit;
    for c in ["state_to_passivity", "pc_to_plant"] {
        f.channels
            .apply_override(&format!("{c}:delay_s={delay_s}"))
            .expect("impairment");
    }
    sim::summarize(&Setup::new(f, &path).expect("loads"))
}

#[test]
fn pc_channel_delay_table() {
    let delays_ms = [0.0, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0, 100.0];
    eprintln!("delay each way | limit 0.5: verdict, PC N / N m | unlimited: verdict, PC N / N m");
    let mut lost = Vec::new();
    let mut at_2ms = None;
    for d in delays_ms {
        let (a, b) = (run(d * 1e-3, 0.5), run(d * 1e-3, f64::INFINITY));
        eprintln!(
            "{d:>5} ms | {:?}, {:.3e} / {:.3e} | {:?}, {:.3e} / {:.3e}",
            a.verdict,
            a.pc.peak_force,
            a.pc.peak_torque,
            b.verdict,
            b.pc.peak_force,
            b.pc.peak_torque
        );
        if b.verdict == Verdict::Converged && a.verdict != Verdict::Converged {
            lost.push(d);
        }
        if d == 2.0 {
            at_2ms = Some(a.verdict);
        }
    }
    assert!(lost.is_empty(), "the limit lost convergence at {lost:?} ms");
    assert_eq!(at_2ms, Some(Verdict::Converged), "limited, 2 ms each way");
}
