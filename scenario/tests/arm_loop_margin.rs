//! The arm gains of the paper scenarios leave the sampled 1 kHz arm loop a delay margin of at
//! least 10 ms (issue: 10 ms of extra delay on `state_to_arm` plus `arm_to_plant`), by the
//! linearised discrete-time analysis of `arm_ctrl::loop_margin`, and every end-effector mode is
//! critically damped. The nonlinear check, in simulation, is `sim/tests/arm_delay_margin.rs`.

use scenario::{Setup, analyse_arm_loop};
use std::path::PathBuf;

#[test]
fn paper_arm_gains_have_at_least_10_ms_of_delay_margin() {
    for name in ["paper_continuous", "paper_multirate", "paper_passivity"] {
        let path =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.toml"));
        let setup = Setup::load(&path).expect("scenario loads");
        // Searching up to 10 ms only: stability at 10 periods is the claim (the full search,
        // 31 ms here, runs in the `arm_loop` example; in this unoptimised test profile a
        // search to 64 periods takes minutes).
        let limit = (0.010 / setup.file.t_m_s).round() as usize;
        let r = analyse_arm_loop(&setup, limit).expect("non-singular");
        let ms = |m: Option<usize>| m.map(|d| d as f64 * setup.file.t_m_s * 1e3);
        eprintln!(
            "{name}: arm loop delay margin {:?} ms (base under PD), {:?} ms (base floating)",
            ms(r.margin_base_controlled),
            ms(r.margin_base_floating)
        );
        for m in [r.margin_base_controlled, r.margin_base_floating] {
            let m = ms(m).expect("stable without delay");
            assert!(m >= 10.0 - 1e-9, "{name}: margin {m} ms");
        }
        for (w, z) in &r.modes {
            assert!((z - 1.0).abs() < 1e-6, "{name}: mode {w} rad/s, zeta {z}");
        }
    }
}
