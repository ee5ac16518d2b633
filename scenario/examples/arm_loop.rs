//! Prints the arm-loop analysis of a scenario: `Λ` at the initial configuration, the task modes
//! of its arm gains and the delay margin of the sampled loop (`scenario::analyse_arm_loop`).
//!
//! `cargo run --release -p scenario --example arm_loop -- scenarios/paper_passivity_printed.toml`

use anyhow::{Context, Result};

fn main() -> Result<()> {
    let path = std::env::args()
        .nth(1)
        .context("usage: arm_loop SCENARIO.toml")?;
    let setup = scenario::Setup::load(&path)?;
    let r = scenario::analyse_arm_loop(&setup, 200)?;
    let t_m_ms = setup.t_m_s() * 1e3;
    println!("{path}: arm kp {:?}", setup.file().arm.kp);
    println!("{path}: arm K_D (N s/m, N m s/rad; from the table or by modal damping):");
    for row in setup.arm_gains().kd().row_iter() {
        println!("  {:10.4?}", row.iter().collect::<Vec<_>>());
    }
    println!(
        "Lambda (floating base), diagonal: {:.4?}",
        r.lambda_floating.diagonal().as_slice()
    );
    println!(
        "Lambda (base held), diagonal:     {:.4?}",
        r.lambda_fixed.diagonal().as_slice()
    );
    let eig = r.lambda_floating.symmetric_eigenvalues();
    println!("Lambda (floating) eigenvalues:    {:.4?}", eig.as_slice());
    for (w, z) in &r.modes {
        println!(
            "task mode: wn {w:8.3} rad/s ({:6.3} Hz), zeta {z:.3}",
            w / std::f64::consts::TAU
        );
    }
    let show = |m: Option<usize>| match m {
        None => "unstable without added delay".to_string(),
        Some(d) if d == r.limit => format!(">= {d} periods ({:.0} ms)", d as f64 * t_m_ms),
        Some(d) => format!("{d} periods ({:.0} ms)", d as f64 * t_m_ms),
    };
    println!(
        "delay margin, base under its PD at T_m: {}",
        show(r.margin_base_controlled)
    );
    println!(
        "delay margin, base floating:            {}",
        show(r.margin_base_floating)
    );
    Ok(())
}
