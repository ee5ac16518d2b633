//! The energy balance of the base port: the observer's `E_obs` (eq. 19) against the true work
//! through the port that the plant integrates (`Tick::e_true`, RK4 at every stage).

use scenario::{ScenarioFile, Setup};
use sim::{SummaryBuilder, Verdict};
use std::path::PathBuf;

fn setup_with(name: &str, change: impl FnOnce(&mut ScenarioFile)) -> Setup {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.toml"));
    let text = std::fs::read_to_string(&path).expect("read");
    let mut file = ScenarioFile::parse(&text, &path).expect("parse");
    change(&mut file);
    Setup::new(file, &path).expect("scenario loads")
}

/// How far `E_obs` is from `E_true` over a run.
struct Gap {
    /// Largest `|ΔE_obs − ΔE_true|` of one period on one dof (J).
    worst_period: f64,
    /// Largest `|E_obs − E_true|` per dof over the run (J).
    worst: [f64; 6],
    final_obs: [f64; 6],
    final_true: [f64; 6],
    /// Lowest summed true energy, and when.
    min_true_sum: (f64, f64),
    periods_pc_active: u64,
    verdict: Verdict,
    ticks: u64,
}

fn run_gap(setup: &Setup) -> Gap {
    let mut g = Gap {
        worst_period: 0.0,
        worst: [0.0; 6],
        final_obs: [0.0; 6],
        final_true: [0.0; 6],
        min_true_sum: (f64::INFINITY, 0.0),
        periods_pc_active: 0,
        verdict: Verdict::Bounded,
        ticks: 0,
    };
    let mut previous: Option<([f64; 6], [f64; 6])> = None;
    let mut b = SummaryBuilder::for_setup(setup);
    let outcome = sim::run(setup, |t| {
        b.add(t);
        let w = t
            .e_true
            .expect("the in-process plant measures the true work");
        let e = t.pc.e_obs;
        assert!(
            w.iter().all(|x| x.is_finite()),
            "t = {}: {w:?}",
            t.state.t_s
        );
        if let Some((pe, pw)) = previous {
            for i in 0..6 {
                let d = ((e[i] - pe[i]) - (w[i] - pw[i])).abs();
                g.worst_period = g.worst_period.max(d);
            }
        }
        for i in 0..6 {
            g.worst[i] = g.worst[i].max((e[i] - w[i]).abs());
        }
        let sum: f64 = w.iter().sum();
        if sum < g.min_true_sum.0 {
            g.min_true_sum = (sum, t.state.t_s);
        }
        if t.pc_applied.iter().any(|f| *f != 0.0) {
            g.periods_pc_active += 1;
        }
        (g.final_obs, g.final_true) = (e, w);
        g.ticks += 1;
        previous = Some((e, w));
        Ok::<(), ()>(())
    })
    .expect("no sink errors");
    g.verdict = b
        .finish(setup.name(), setup.verdict(), outcome.trip, 0.0)
        .verdict;
    g
}

fn print(name: &str, g: &Gap) {
    let f = |v: &[f64; 6]| {
        v.iter()
            .map(|x| format!("{x:.3e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    eprintln!(
        "{name}: {:?}, {} periods, PC active in {}\n  max |E_obs - E_true| per dof [J]: {}\n  \
         final E_obs [J]: {}\n  final E_true [J]: {}\n  lowest sum of E_true {:.4e} J at {} s\n  \
         worst one-period gap {:.3e} J",
        g.verdict,
        g.ticks,
        g.periods_pc_active,
        f(&g.worst),
        f(&g.final_obs),
        f(&g.final_true),
        g.min_true_sum.0,
        g.min_true_sum.1,
        g.worst_period
    );
}

/// `sampling = "exact"` books the work of the wrench held over each period, which is what the
/// plant's integrator does through the port: period by period they agree to round-off, PC
/// periods included.
#[test]
fn the_exact_observer_books_the_true_work_of_every_period() {
    let setup = setup_with("paper_passivity", |f| f.duration_s = 20.0);
    let g = run_gap(&setup);
    print("paper_passivity, 20 s", &g);
    assert!(g.periods_pc_active > 100, "the PC terms were exercised");
    assert!(
        g.worst_period < 1e-9,
        "one-period gap {:e} J",
        g.worst_period
    );
}

/// Each paper scenario (eq. 19 as printed) against the true work, printed for the record: the
/// observer books `F_b(k) ẋ(k) T_m` for the period that follows `x(k)`, the plant integrates
/// what the held force did.
#[test]
fn the_paper_observer_against_the_true_work() {
    for name in [
        "paper_continuous",
        "paper_multirate",
        "paper_passivity_printed",
    ] {
        let setup = setup_with(name, |_| {});
        let g = run_gap(&setup);
        print(name, &g);
        // Eq. (19) is not the port's work period by period (the exact observer is, to 1e-12).
        assert!(g.worst_period > 1e-9, "{name}: {:e}", g.worst_period);
        if name == "paper_passivity_printed" {
            // README, "Energy budget": on every rotation axis the port has delivered more than
            // 0.1 mJ by 60 s that the observer does not see.
            for i in 3..6 {
                assert!(
                    g.final_true[i] < g.final_obs[i] - 1e-4,
                    "dof {i}: true {:e}, observed {:e}",
                    g.final_true[i],
                    g.final_obs[i]
                );
            }
        }
    }
}

/// `paper_passivity_printed` keeps eqs. (19)-(21) as they were before the exact sampling and the budget
/// existed: replaying the recorded periods through the formulas written out here gives the
/// observer's energy, damping and PC force bit for bit.
#[test]
fn paper_passivity_printed_runs_eqs_19_to_21_as_printed() {
    let setup = setup_with("paper_passivity_printed", |f| f.duration_s = 20.0);
    let p = setup.file().passivity;
    let t_m = setup.t_m_s();
    let (mut e, mut v_prev) = ([0.0f64; 6], [0.0f64; 6]);
    let mut periods = 0u64;
    sim::run(&setup, |t| {
        let v = t.state.base_twist();
        for i in 0..6 {
            // Eq. (19), absorbed positive; the PC term with what the plant applied.
            e[i] = e[i] + -t.base.f_b[i] * v[i] * t_m + -t.state.pc_applied[i] * v_prev[i] * t_m;
            assert_eq!(
                t.pc.e_obs[i].to_bits(),
                e[i].to_bits(),
                "E_obs at {}",
                t.state.t_s
            );
            // Eqs. (20)-(21), deficit "paper", E(0) = 0, dead zone, no cap.
            let v_min = if i < 3 {
                p.v_min_linear
            } else {
                p.v_min_angular
            };
            let (beta, f_pc) = if e[i] < -p.e0[i] && v[i].abs() >= v_min {
                let force = -e[i] / (v[i].abs() * t_m);
                (force / v[i].abs(), -force.copysign(v[i]))
            } else {
                (0.0, 0.0)
            };
            assert_eq!(t.pc.beta[i].to_bits(), beta.to_bits());
            assert_eq!(t.pc.f_pc[i].to_bits(), f_pc.to_bits());
        }
        v_prev = v;
        periods += 1;
        Ok::<(), ()>(())
    })
    .expect("no sink errors");
    assert_eq!(periods, 20_000);
}
