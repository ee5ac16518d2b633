//! The observer on a moving reference where the truth is known: a 150 kg base on one axis,
//! driven every T_m by `F = K_P (x_ref − x) + K_D (v_ref − v) + m a_ref` along a minimum-jerk
//! move of 0.5 m in 5 s, starting on the reference. It tracks perfectly up to the sampling's
//! O(T_m) error, so the loop generates nothing: an observer that tells active from passive
//! must read no activity. The regulation observer (eq. 19 on `(F_b, ẋ_b)`) reads the kinetic
//! energy the reference asks for, ½ m v_ref², as generated energy; the tracking observer
//! (`PassivityUnit::with_reference`, module `reference_flow`) reads none, with either sampling,
//! and its PC stays off. The same observer still reads an anti-damped loop as active.
#![allow(clippy::unwrap_used)]

use messages::{BaseCommand, PcCommand, PlantState};
use nalgebra::{UnitQuaternion, Vector3};
use passivity::{BaseSpring, EnergySampling, PassivityConfig, PassivityUnit, PortPassivity};
use trajectory::{MinJerk, MinJerkProfile, Reference, Trajectory};

const M: f64 = 150.0;
const KP: f64 = 500.0;
const SECONDS: f64 = 7.0;

fn reference() -> Reference {
    Reference {
        position: Vector3::zeros(),
        orientation: UnitQuaternion::identity(),
        trajectory: Some(Trajectory::MinJerk(MinJerk {
            profile: MinJerkProfile {
                start_s: 0.5,
                duration_s: 5.0,
            },
            displacement: Vector3::new(0.5, 0.0, 0.0),
            rotation: Vector3::zeros(),
        })),
    }
}

/// Lowest `E_obs` on x, and the number of periods the PC acted.
fn run(tracking: bool, pc: bool, sampling: EnergySampling, kd: f64, t_m: f64) -> (f64, u64) {
    let config = PassivityConfig {
        enabled: pc,
        sampling,
        // The reference flow is the subject here; the unit has no robot for the limit.
        beta_limit: f64::INFINITY,
        ..PassivityConfig::default()
    };
    let spring = BaseSpring {
        kp: [KP, 0.0, 0.0, 0.0, 0.0, 0.0],
        position: Vector3::zeros(),
        orientation: UnitQuaternion::identity(),
    };
    let mut unit = PassivityUnit::new(PortPassivity::new(&config, t_m).unwrap(), spring);
    if tracking {
        unit = unit.with_reference(reference());
    }
    let r = reference();
    let (mut x, mut v, mut pc_prev, mut f_prev) = (0.0, 0.0, [0.0; 6], [0.0; 6]);
    let (mut min_e, mut active) = (f64::MAX, 0);
    for k in 0..(SECONDS / t_m) as u64 {
        let t = k as f64 * t_m;
        let s = r.sample(t);
        let f = KP * (s.position.x - x) + kd * (s.twist[0] - v) + M * s.acceleration[0];
        let state = PlantState {
            tick: k,
            t_s: t,
            base_pos: [x, 0.0, 0.0],
            base_quat: [1.0, 0.0, 0.0, 0.0],
            base_vel: [v, 0.0, 0.0],
            pc_applied: pc_prev,
            base_applied: f_prev,
            ..PlantState::default()
        };
        let base = BaseCommand {
            f_b: [f, 0.0, 0.0, 0.0, 0.0, 0.0],
            ..BaseCommand::default()
        };
        let out: PcCommand = unit.step(&state, &base).unwrap();
        min_e = min_e.min(out.e_obs[0]);
        if out.f_pc[0] != 0.0 {
            active += 1;
        }
        // The force (PC included) held over the period: exact for a point mass.
        let total = f + out.f_pc[0];
        x += v * t_m + 0.5 * total / M * t_m * t_m;
        v += total / M * t_m;
        pc_prev = out.f_pc;
        f_prev = base.f_b;
    }
    (min_e, active)
}

#[test]
fn a_perfectly_tracked_reference_reads_no_activity() {
    // ½ m v_peak², v_peak = 1.875 * 0.5 / 5 = 0.1875 m/s: 2.64 J.
    let kinetic = 0.5 * M * 0.1875f64.powi(2);
    for sampling in [EnergySampling::Paper, EnergySampling::Exact] {
        // Observer alone (PC off): what it reads.
        let (naive, _) = run(false, false, sampling, 600.0, 1e-3);
        let (tracked, _) = run(true, false, sampling, 600.0, 1e-3);
        let (finer, _) = run(true, false, sampling, 600.0, 0.5e-3);
        // PC on: whether it acts.
        let (_, naive_active) = run(false, true, sampling, 600.0, 1e-3);
        let (_, tracked_active) = run(true, true, sampling, 600.0, 1e-3);
        // The regulation observer books (most of) the commanded kinetic energy as generated
        // and its PC fights the motion; the tracking observer reads nothing and stays off.
        assert!(naive < -0.5 * kinetic, "{sampling:?}: {naive} J");
        assert!(naive_active > 100, "{sampling:?}: {naive_active}");
        // What is left is the loop's own O(T_m) tracking error (each force is held over its
        // period while the reference moves on), the same with both samplings: below 1e-4 of
        // the kinetic energy, and halving with T_m, i.e. not a booked reference flow.
        assert!(tracked > -1e-4 * kinetic, "{sampling:?}: {tracked} J");
        assert!(
            finer.abs() <= 0.55 * tracked.abs() || tracked.abs() < 1e-9,
            "{sampling:?}: {tracked} J at 1 ms, {finer} J at 0.5 ms"
        );
        assert_eq!(tracked_active, 0, "{sampling:?}");
    }
}

#[test]
fn an_anti_damped_loop_on_the_reference_is_still_active() {
    // K_D < 0: the loop amplifies its tracking error; the tracking observer must see that.
    let (tracked, _) = run(true, false, EnergySampling::Paper, -300.0, 1e-3);
    assert!(tracked < -1e-3, "{tracked} J");
    let (_, active) = run(true, true, EnergySampling::Paper, -300.0, 1e-3);
    assert!(active > 0);
}
