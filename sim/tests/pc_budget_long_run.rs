//! `scenarios/paper_passivity.toml`: the exact observer with the spring energy budget
//! (README, "Energy budget"). It converges within 10 s and stays converged for 600 s; with a
//! fast base loop the PC never acts; without the PC the slow base loop still diverges.

use scenario::{ScenarioFile, Setup};
use sim::{Summary, SummaryBuilder, Verdict};
use std::path::PathBuf;

fn setup_with(change: impl FnOnce(&mut ScenarioFile)) -> Setup {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper_passivity.toml");
    let text = std::fs::read_to_string(&path).expect("read");
    let mut file = ScenarioFile::parse(&text, &path).expect("parse");
    change(&mut file);
    Setup::new(file, &path).expect("scenario loads")
}

/// What the tests look at: the summary, the four error norms relative to their initial values
/// (base position, base rotation, end-effector position, end-effector rotation), the last time
/// any was at or above 1 %, the largest over time windows, the PC's activity.
struct Run {
    summary: Summary,
    /// Last `t` at which some error was at least 1 % of its initial value.
    last_above_1pct: f64,
    /// Largest relative error (any of the four) over `[60, 120)` s and over the last 60 s.
    max_60_120: f64,
    max_last_60: f64,
    pc_periods: u64,
}

fn run(setup: &Setup) -> Run {
    let mut b = SummaryBuilder::for_setup(setup);
    let end = setup.file().duration_s;
    let mut initial: Option<[f64; 4]> = None;
    let (mut last_above, mut max_a, mut max_b, mut pc) = (0.0f64, 0.0f64, 0.0f64, 0u64);
    let outcome = sim::run(setup, |t| {
        b.add(t);
        let now = [
            t.base_err.pos.norm(),
            t.base_err.angle,
            t.ee_err.pos.norm(),
            t.ee_err.angle,
        ];
        let i0 = *initial.get_or_insert(now);
        let worst = (0..4).map(|i| now[i] / i0[i]).fold(0.0, f64::max);
        let time = t.state.t_s;
        if worst >= 0.01 {
            last_above = time;
        }
        if (60.0..120.0).contains(&time) {
            max_a = max_a.max(worst);
        }
        if time >= end - 60.0 {
            max_b = max_b.max(worst);
        }
        if t.pc_applied.iter().any(|f| *f != 0.0) || t.pc.f_pc.iter().any(|f| *f != 0.0) {
            pc += 1;
        }
        Ok::<(), ()>(())
    })
    .expect("no sink errors");
    let summary = b.finish(setup.name(), setup.verdict(), outcome.trip, 0.0);
    eprintln!(
        "{} (t_b {} s, PC {}): {}",
        setup.name(),
        setup.t_b_s(),
        setup.file().passivity.enabled,
        serde_json::to_string(&summary).unwrap_or_default()
    );
    Run {
        summary,
        last_above_1pct: last_above,
        max_60_120: max_a,
        max_last_60: max_b,
        pc_periods: pc,
    }
}

/// The acceptance run: 600 s in one process (about 10 s in release, longer here).
#[test]
fn converges_within_ten_seconds_and_does_not_grow_over_600_s() {
    let r = run(&setup_with(|f| f.duration_s = 600.0));
    eprintln!(
        "every error below 1 % of its initial value from t = {} s; largest relative error \
         over 60-120 s {:.3e}, over 540-600 s {:.3e}; PC active in {} periods",
        r.last_above_1pct, r.max_60_120, r.max_last_60, r.pc_periods
    );
    assert_eq!(r.summary.verdict, Verdict::Converged);
    assert!(r.summary.stopped.is_none());
    assert!(
        r.last_above_1pct < 10.0,
        "above 1 % at {} s",
        r.last_above_1pct
    );
    assert!(
        r.max_last_60 <= r.max_60_120,
        "growing: {:e} over the last 60 s against {:e} over 60-120 s",
        r.max_last_60,
        r.max_60_120
    );
    assert!(r.pc_periods > 0, "the PC did act at T_b = 0.5 s");
}

/// At `T_b = 1 ms` the sampled loop is passive (the paper's continuous case): the budget never
/// runs out, the PC never acts, and the run is the run without the PC.
#[test]
fn with_a_fast_base_loop_the_pc_never_acts() {
    let fast = |f: &mut ScenarioFile| {
        f.t_b_s = 0.001;
        f.duration_s = 10.0;
    };
    let r = run(&setup_with(fast));
    assert_eq!(r.pc_periods, 0, "PC acted");
    assert_eq!(r.summary.pc.periods_active, 0);
    let off = run(&setup_with(|f| {
        fast(f);
        f.passivity.enabled = false;
    }));
    assert_eq!(r.summary.base_error, off.summary.base_error);
    assert_eq!(r.summary.ee_error, off.summary.ee_error);
}

/// The budget does not stabilise anything by itself: without the PC, `T_b = 0.5 s` diverges.
#[test]
fn without_the_pc_the_slow_base_loop_diverges() {
    let r = run(&setup_with(|f| f.passivity.enabled = false));
    assert_eq!(r.summary.verdict, Verdict::Diverged);
    assert_eq!(r.pc_periods, 0);
}
