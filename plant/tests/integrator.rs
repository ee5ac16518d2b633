//! The integrator against the physics it must keep: momentum and energy in free flight, and its
//! order of convergence.

use model::{Data, Model, ModelOptions, kinetic_energy, momentum};
use nalgebra::{DVector, UnitQuaternion, Vector3};
use plant::{Rk4, RobotState};

fn robot() -> Model {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/satellite_lwr.urdf");
    Model::from_urdf_file(path, &ModelOptions::accepting(&[model::PAPER_LINK_4]))
        .expect("paper robot loads")
}

/// A tumbling, drifting satellite with a moving arm: every body has momentum.
fn moving_state(model: &Model) -> RobotState {
    let mut s = RobotState::rest(model);
    s.cfg.base_pos = Vector3::new(0.2, -0.1, 0.3);
    s.cfg.base_quat = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
    s.cfg.q = DVector::from_column_slice(&[0.1, 0.6, -0.2, -1.1, 0.3, 0.7, -0.4]);
    s.nu = DVector::from_column_slice(&[
        0.02, -0.01, 0.015, 0.03, -0.05, 0.04, 0.3, -0.2, 0.25, 0.4, -0.3, 0.35, -0.5,
    ]);
    s
}

fn simulate(model: &Model, s: &mut RobotState, force: &DVector<f64>, dt: f64, t: f64) {
    let mut data = Data::new(model);
    let mut rk = Rk4::new(model);
    let steps = (t / dt).round() as usize;
    for _ in 0..steps {
        rk.step(model, &mut data, s, force, dt);
    }
}

#[test]
fn free_flight_conserves_momentum_and_energy_for_ten_seconds() {
    let model = robot();
    let mut data = Data::new(&model);
    let mut rk = Rk4::new(&model);
    let mut s = moving_state(&model);
    let zero = DVector::zeros(model.nv());
    let p0 = momentum(&model, &mut data, &s.cfg, &s.nu);
    let e0 = kinetic_energy(&model, &mut data, &s.cfg, &s.nu);
    let (mut worst_lin, mut worst_ang, mut worst_e) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..10_000 {
        rk.step(&model, &mut data, &mut s, &zero, 1e-3);
        let p = momentum(&model, &mut data, &s.cfg, &s.nu);
        let e = kinetic_energy(&model, &mut data, &s.cfg, &s.nu);
        worst_lin = worst_lin.max(
            (p.fixed_rows::<3>(0) - p0.fixed_rows::<3>(0)).norm() / p0.fixed_rows::<3>(0).norm(),
        );
        worst_ang = worst_ang.max(
            (p.fixed_rows::<3>(3) - p0.fixed_rows::<3>(3)).norm() / p0.fixed_rows::<3>(3).norm(),
        );
        worst_e = worst_e.max((e - e0).abs() / e0);
    }
    eprintln!(
        "10 s at 1 kHz: relative drift linear {worst_lin:e}, angular {worst_ang:e}, energy {worst_e:e}"
    );
    assert!(
        worst_lin < 1e-9 && worst_ang < 1e-9,
        "momentum drift {worst_lin:e} {worst_ang:e}"
    );
    assert!(worst_e < 1e-6, "energy drift {worst_e:e}");
    assert!((s.cfg.base_quat.quaternion().norm() - 1.0).abs() < 1e-15);
}

/// Joint torques are internal: whatever the arm does, the total momentum stays put.
#[test]
fn joint_torques_do_not_change_total_momentum() {
    let model = robot();
    let mut data = Data::new(&model);
    let mut rk = Rk4::new(&model);
    let mut s = moving_state(&model);
    let p0 = momentum(&model, &mut data, &s.cfg, &s.nu);
    let q_ref = s.cfg.q.clone();
    let mut force = DVector::zeros(model.nv());
    let mut worst = 0.0f64;
    for _ in 0..5_000 {
        // A joint-space PD towards the start: internal torques that move the arm a lot.
        for j in 0..model.nj() {
            force[6 + j] = -20.0 * (s.cfg.q[j] - q_ref[j] - 0.5) - 2.0 * s.nu[6 + j];
        }
        rk.step(&model, &mut data, &mut s, &force, 1e-3);
        let p = momentum(&model, &mut data, &s.cfg, &s.nu);
        worst = worst.max((p - p0).norm() / p0.norm());
    }
    eprintln!("5 s with joint PD torques: relative momentum drift {worst:e}");
    assert!(worst < 1e-9, "momentum drift {worst:e}");
}

/// Halving the step cuts the error about 16x: fourth order, on SO(3) as well.
#[test]
fn rk4_converges_with_order_four() {
    let model = robot();
    let mut force = DVector::zeros(model.nv());
    for (i, f) in force.iter_mut().enumerate() {
        *f = [
            3.0, -2.0, 1.0, 0.5, -0.4, 0.3, 1.0, -0.8, 0.5, 0.4, -0.2, 0.1, 0.05,
        ][i];
    }
    let t = 1.0;
    let mut reference = moving_state(&model);
    simulate(&model, &mut reference, &force, 1e-4, t);
    let error = |dt: f64| {
        let mut s = moving_state(&model);
        simulate(&model, &mut s, &force, dt, t);
        let dq = (&s.cfg.q - &reference.cfg.q).norm();
        let dp = (s.cfg.base_pos - reference.cfg.base_pos).norm();
        let dr = s.cfg.base_quat.angle_to(&reference.cfg.base_quat);
        let dv = (&s.nu - &reference.nu).norm();
        dq + dp + dr + dv
    };
    let errors: Vec<f64> = [0.02, 0.01, 0.005].iter().map(|&dt| error(dt)).collect();
    let ratios = [errors[0] / errors[1], errors[1] / errors[2]];
    eprintln!("errors {errors:?}, ratios {ratios:?}");
    for r in ratios {
        assert!((13.5..18.5).contains(&r), "ratio {r} is not about 16");
    }
}

/// The base port's work that `Rk4::base_work` reports is the work that reached the robot: with
/// no joint torque, the kinetic energy changes by exactly the work of the base wrench (up to
/// the integrator's own error), and for translation it is the force times the displacement.
#[test]
fn base_work_is_the_energy_the_base_wrench_puts_in() {
    let model = robot();
    let mut data = Data::new(&model);
    let mut rk = Rk4::new(&model);
    let mut s = moving_state(&model);
    let mut force = DVector::zeros(model.nv());
    let e0 = kinetic_energy(&model, &mut data, &s.cfg, &s.nu);
    let (mut work, mut moved, mut worst_lin) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..2_000 {
        // A wrench that changes every period, as a held controller output does.
        let t = k as f64 * 1e-3;
        for i in 0..6 {
            force[i] = 40.0 * (3.0 * t + i as f64).sin();
        }
        let p0 = s.cfg.base_pos;
        rk.step(&model, &mut data, &mut s, &force, 1e-3);
        let w = rk.base_work();
        let dp = s.cfg.base_pos - p0;
        for i in 0..3 {
            worst_lin = worst_lin.max((w[i] - force[i] * dp[i]).abs());
        }
        work += w.sum();
        moved += w.abs().sum();
    }
    let e = kinetic_energy(&model, &mut data, &s.cfg, &s.nu);
    let balance = ((e - e0) - work).abs();
    eprintln!(
        "2 s, base wrench 40 N: dE = {:e} J, base work {work:e} J, balance {balance:e} J, \
         F.dp worst {worst_lin:e} J",
        e - e0
    );
    assert!(moved > 1.0, "the wrench did work: {moved}");
    assert!(balance < 1e-9 * moved, "energy balance {balance:e}");
    assert!(worst_lin < 1e-12, "F dp {worst_lin:e}");
}
