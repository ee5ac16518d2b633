//! The checks that Pinocchio, RBDL and RigidBodyDynamics.jl run on their dynamics, on the
//! paper's satellite + LWR: see `shared/notes/dynamics-verification.md`.

mod common;
use common::*;
use model::{
    Configuration, Data, aba, crba, ee_twist, jacobians, kinetic_energy, nonlinear_effects, rnea,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};

const SAMPLES: usize = 50;

#[test]
fn paper_robot_has_the_paper_masses() {
    let m = robot();
    assert_eq!(m.nj(), 7);
    assert_eq!(m.nv(), 13);
    let arm: f64 = [2.71, 2.71, 2.54, 2.50, 1.30, 1.57, 4.1].iter().sum();
    assert!((m.total_mass() - (150.0 + arm)).abs() < 1e-12);
    // The base frame is at the base centre of mass with the paper's inertia.
    let base = &m.bodies[0].inertia;
    assert!(base.h.norm() < 1e-12);
    assert!((base.io - Matrix3::from_diagonal(&Vector3::new(38.0, 20.0, 23.0))).norm() < 1e-12);
    assert_eq!(m.frames[m.ee_frame].name, "lwr_ee");
}

#[test]
fn aba_equals_inverse_mass_matrix_times_force_minus_bias() {
    for model in [robot(), robot_with_gravity()] {
        let mut data = Data::new(&model);
        let mut rng = Rng(1);
        for _ in 0..SAMPLES {
            let cfg = rng.config(&model);
            let nu = rng.vec(model.nv(), 1.0);
            let f = rng.vec(model.nv(), 20.0);
            let ddq = aba(&model, &mut data, &cfg, &nu, &f).clone();
            let h = crba(&model, &mut data, &cfg).clone();
            let c = nonlinear_effects(&model, &mut data, &cfg, &nu).clone();
            let expected = h
                .cholesky()
                .expect("H is positive definite")
                .solve(&(&f - &c));
            let e = rel_err(&ddq, &expected);
            assert!(e < 1e-11, "relative error {e:e}");
        }
    }
}

#[test]
fn rnea_inverts_aba() {
    for model in [robot(), robot_with_gravity()] {
        let mut data = Data::new(&model);
        let mut rng = Rng(2);
        for _ in 0..SAMPLES {
            let cfg = rng.config(&model);
            let nu = rng.vec(model.nv(), 1.0);
            let f = rng.vec(model.nv(), 20.0);
            let ddq = aba(&model, &mut data, &cfg, &nu, &f).clone();
            let back = rnea(&model, &mut data, &cfg, &nu, &ddq).clone();
            let e = rel_err(&back, &f);
            assert!(e < 1e-10, "relative error {e:e}");
        }
    }
}

#[test]
fn mass_matrix_columns_from_rnea() {
    let model = robot_with_gravity();
    let mut data = Data::new(&model);
    let mut rng = Rng(3);
    let nv = model.nv();
    for _ in 0..10 {
        let cfg = rng.config(&model);
        let zero = DVector::zeros(nv);
        let g = rnea(&model, &mut data, &cfg, &zero, &zero).clone();
        let h = crba(&model, &mut data, &cfg).clone();
        for i in 0..nv {
            let mut e = DVector::zeros(nv);
            e[i] = 1.0;
            let col = rnea(&model, &mut data, &cfg, &zero, &e) - &g;
            let err = (&col - h.column(i)).norm() / h.norm();
            assert!(err < 1e-12, "column {i}: {err:e}");
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let model = robot();
    let mut data = Data::new(&model);
    let mut rng = Rng(4);
    for _ in 0..SAMPLES {
        let cfg = rng.config(&model);
        let h = crba(&model, &mut data, &cfg).clone();
        assert!((&h - h.transpose()).norm() <= 1e-14 * h.norm());
        let eig = h.clone().symmetric_eigenvalues();
        assert!(eig.min() > 0.0, "smallest eigenvalue {}", eig.min());
        assert!(h.cholesky().is_some());
    }
}

#[test]
fn kinetic_energy_is_half_nu_h_nu() {
    let model = robot();
    let mut data = Data::new(&model);
    let mut rng = Rng(5);
    for _ in 0..SAMPLES {
        let cfg = rng.config(&model);
        let nu = rng.vec(model.nv(), 1.0);
        let h = crba(&model, &mut data, &cfg).clone();
        let quad = 0.5 * nu.dot(&(&h * &nu));
        let sum = kinetic_energy(&model, &mut data, &cfg, &nu);
        assert!((quad - sum).abs() <= 1e-12 * sum, "{quad} vs {sum}");
    }
}

/// `dE/dt = tau . dq + F_b . xdot_b` along the exact flow of the dynamics, with `dE/dt` taken
/// by a Richardson-extrapolated central difference (error O(h^4)), independent of any
/// integrator.
#[test]
fn power_flow_equals_input_power() {
    let model = robot();
    let mut data = Data::new(&model);
    let mut rng = Rng(6);
    let mut worst: f64 = 0.0;
    for _ in 0..SAMPLES {
        let cfg = rng.config(&model);
        let nu = rng.vec(model.nv(), 1.0);
        // Joint torques of a few N m: the distal links are light (link 7 about 0.002 kg m^2), so
        // large torques give accelerations whose high derivatives swamp any finite difference.
        let mut f = rng.vec(model.nv(), 1.0);
        f.rows_mut(0, 6).scale_mut(20.0);
        let ddq = aba(&model, &mut data, &cfg, &nu, &f).clone();
        let mut energy_at = |h: f64| {
            // Second-order Taylor step of the flow, enough for a central difference.
            let mut c: Configuration = cfg.clone();
            let v_mid = &nu + &ddq * (0.5 * h);
            c.integrate(&v_mid, h);
            let v = &nu + &ddq * h;
            kinetic_energy(&model, &mut data, &c, &v)
        };
        let d = |h: f64, e: &mut dyn FnMut(f64) -> f64| (e(h) - e(-h)) / (2.0 * h);
        let h = 1e-4;
        let d1 = d(h, &mut energy_at);
        let d2 = d(h / 2.0, &mut energy_at);
        let de_dt = (4.0 * d2 - d1) / 3.0;
        let power = f.dot(&nu);
        let scale = power
            .abs()
            .max(kinetic_energy(&model, &mut data, &cfg, &nu));
        let err = (de_dt - power).abs() / scale;
        worst = worst.max(err);
        assert!(err < 1e-10, "dE/dt {de_dt} vs power {power}: {err:e}");
    }
    eprintln!("power flow: worst relative error {worst:e}");
}

/// Columns of `[J_b J_m]` against central differences of the end-effector pose, moving the
/// base orientation on SO(3) through the exponential map.
#[test]
fn jacobians_match_finite_differences() {
    let model = robot();
    let mut data = Data::new(&model);
    let mut rng = Rng(7);
    let nv = model.nv();
    for _ in 0..10 {
        let cfg = rng.config(&model);
        jacobians(&model, &mut data, &cfg);
        let mut j = DMatrix::zeros(6, nv);
        j.view_mut((0, 0), (6, 6)).copy_from(&data.jb);
        j.view_mut((0, 6), (6, model.nj())).copy_from(&data.jm);
        let h = 1e-6;
        for i in 0..nv {
            let mut e = DVector::zeros(nv);
            e[i] = 1.0;
            let mut plus = cfg.clone();
            plus.integrate(&e, h);
            let mut minus = cfg.clone();
            minus.integrate(&e, -h);
            jacobians(&model, &mut data, &plus);
            let (pp, rp) = (data.ee.translation, data.ee.rotation);
            jacobians(&model, &mut data, &minus);
            let (pm, rm) = (data.ee.translation, data.ee.rotation);
            let lin = (pp - pm) / (2.0 * h);
            // vee((dR - dR^T) / 2) = sin(angle) axis, exact to O(h^3) and free of the
            // cancellation in acos(trace) that `scaled_axis` suffers at tiny angles.
            let dr = rp * rm.transpose();
            let ang = Vector3::new(
                dr[(2, 1)] - dr[(1, 2)],
                dr[(0, 2)] - dr[(2, 0)],
                dr[(1, 0)] - dr[(0, 1)],
            ) / (4.0 * h);
            let fd = Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
            let err = (fd - j.column(i)).norm();
            assert!(err < 1e-8, "column {i}: {err:e}");
        }
        // eq. (2) composes the two.
        let nu = rng.vec(nv, 1.0);
        jacobians(&model, &mut data, &cfg);
        let twist = ee_twist(&data, &nu);
        assert!((twist - &j * &nu).norm() < 1e-12);
    }
}

/// A single rigid body is a hand-checkable case: Newton-Euler in world coordinates.
#[test]
fn single_body_matches_newton_euler() {
    let urdf = r#"<robot name="box"><link name="b"><inertial><origin xyz="0.1 -0.2 0.3" rpy="0.2 0.1 -0.4"/>
        <mass value="3"/><inertia ixx="2" ixy="0.1" ixz="0" iyy="3" iyz="-0.2" izz="4"/></inertial></link></robot>"#;
    let model = model::Model::from_urdf_str(urdf, &model::ModelOptions::default()).expect("loads");
    assert_eq!(model.nj(), 0);
    let mut data = Data::new(&model);
    let mut rng = Rng(8);
    let cfg = rng.config(&model);
    let nu = rng.vec(6, 1.0);
    let f = rng.vec(6, 5.0);
    let ddq = aba(&model, &mut data, &cfg, &nu, &f).clone();
    let r = *cfg.base_quat.to_rotation_matrix().matrix();
    let i_body = model.bodies[0].inertia.inertia_at_com();
    let iw = r * i_body * r.transpose();
    let w = Vector3::new(nu[3], nu[4], nu[5]);
    let force = Vector3::new(f[0], f[1], f[2]);
    let torque = Vector3::new(f[3], f[4], f[5]);
    let acc = force / 3.0;
    let alpha = iw.try_inverse().expect("invertible") * (torque - w.cross(&(iw * w)));
    assert!((Vector3::new(ddq[0], ddq[1], ddq[2]) - acc).norm() < 1e-13);
    assert!((Vector3::new(ddq[3], ddq[4], ddq[5]) - alpha).norm() < 1e-12);
}

#[test]
fn gravity_bias_holds_the_whole_weight() {
    let model = robot_with_gravity();
    let mut data = Data::new(&model);
    let mut rng = Rng(9);
    let cfg = rng.config(&model);
    let zero = DVector::zeros(model.nv());
    let c = nonlinear_effects(&model, &mut data, &cfg, &zero).clone();
    let weight = model.gravity * model.total_mass();
    assert!((Vector3::new(c[0], c[1], c[2]) + weight).norm() < 1e-10);
}
