//! Closed-loop check on the simplest multi-rate system: a 1 kg mass driven by a
//! spring-damper controller sampled every T_b = 0.5 s and held, plant and PO/PC every
//! T_m = 1 ms (the paper's rates; ω T_b = 5, strongly unstable without PC). E(0) = initial
//! spring energy, threshold deficit, PC applied at the fast rate.
#![allow(clippy::unwrap_used)]

use nalgebra::{Matrix6, Vector6};
use passivity::{
    Deficit, EnergySampling, PassivityConfig, PcApplication, PortPassivity, PortSample,
    spring_energy_per_dof,
};

const T_M: f64 = 1e-3;
const N: u32 = 500;
const KP: f64 = 100.0;
const KD: f64 = 2.0;
const M: f64 = 1.0;
const X0: f64 = 0.1;

struct Run {
    max_kinetic: f64,
    final_e_obs: f64,
    min_e_obs: f64,
    /// min over k of E_obs(k) + |F_b(k) v(k)| T_m (E_obs after the PC's last correction).
    min_corrected_e_obs: f64,
}

fn run(config: PassivityConfig, seconds: f64) -> Run {
    let mut port = PortPassivity::new(&config, T_M).unwrap();
    let (mut x, mut v) = (X0, 0.0);
    let mut x_prev = x;
    let mut f_b = 0.0;
    let mut applied_prev = Vector6::zeros();
    let mut r = Run {
        max_kinetic: 0.0,
        final_e_obs: 0.0,
        min_e_obs: f64::MAX,
        min_corrected_e_obs: f64::MAX,
    };
    for k in 0..(seconds / T_M) as u64 {
        if k % u64::from(N) == 0 {
            f_b = -KP * x - KD * v; // slow controller, zero-order held
        }
        let fb = Vector6::new(f_b, 0.0, 0.0, 0.0, 0.0, 0.0);
        let xd = Vector6::new(v, 0.0, 0.0, 0.0, 0.0, 0.0);
        let out = port
            .step(&PortSample {
                f_b: fb,
                xdot_b: xd,
                dx_b: Vector6::new(x - x_prev, 0.0, 0.0, 0.0, 0.0, 0.0),
                f_pc_applied_prev: applied_prev,
                // The mass alone: A = 1/M on every dof (read by the damping limit).
                mobility: Some(Matrix6::identity() / M),
                ..PortSample::default()
            })
            .unwrap();
        x_prev = x;
        // Eq. (22): the PC force as it reaches the actuators (held with F_b at the slow rate).
        let applied = match config.application {
            PcApplication::FastRate => out.f_pc,
            PcApplication::SlowRate if k % u64::from(N) == 0 => out.f_pc,
            PcApplication::SlowRate => applied_prev,
        };
        assert!(applied.iter().all(|f| f.is_finite()));
        // Plant: semi-implicit Euler on the mass.
        v += (f_b + applied[0]) / M * T_M;
        x += v * T_M;
        applied_prev = applied;
        r.max_kinetic = r.max_kinetic.max(0.5 * M * v * v);
        r.final_e_obs = out.e_obs[0];
        r.min_e_obs = r.min_e_obs.min(out.e_obs[0]);
        r.min_corrected_e_obs = r
            .min_corrected_e_obs
            .min(out.e_obs[0] + (f_b * xd[0]).abs() * T_M);
    }
    r
}

fn config(enabled: bool, sampling: EnergySampling) -> PassivityConfig {
    PassivityConfig {
        enabled,
        e0: spring_energy_per_dof(&[KP; 6], &Vector6::new(X0, 0.0, 0.0, 0.0, 0.0, 0.0)),
        deficit: Deficit::Threshold,
        application: PcApplication::FastRate,
        sampling,
        ..PassivityConfig::default()
    }
}

const E0: f64 = 0.5 * KP * X0 * X0;

#[test]
fn without_pc_the_observer_sees_activity() {
    let r = run(config(false, EnergySampling::Paper), 20.0);
    assert!(r.final_e_obs < -100.0 * E0, "{}", r.final_e_obs);
    assert!(r.max_kinetic > 100.0 * E0, "{}", r.max_kinetic);
}

#[test]
fn paper_sampling_keeps_observer_passive() {
    // The PC restores E_obs to -E(0) each sample (up to the newest sample's drop) ...
    let r = run(config(true, EnergySampling::Paper), 20.0);
    assert!(
        r.min_corrected_e_obs > -E0 - 1e-9,
        "{}",
        r.min_corrected_e_obs
    );
    // ... and the plant gains far less than without PC, but more than E(0): eq. (19) misses
    // the in-sample work of held forces (≈ ½ F² T² / m per sample), see EnergySampling.
    assert!(r.max_kinetic < 10.0 * E0, "{}", r.max_kinetic);
}

#[test]
fn exact_sampling_bounds_plant_energy_by_initial_storage() {
    let r = run(config(true, EnergySampling::Exact), 60.0);
    assert!(r.min_e_obs > -1.1 * E0, "{}", r.min_e_obs);
    assert!(r.max_kinetic < 1.02 * E0, "{}", r.max_kinetic);
}
