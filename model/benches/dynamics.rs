//! Speed of the algorithms on the paper's 13-dof satellite + LWR, for comparison with
//! Pinocchio's figures on the same structure (README, "Speed"); and ABA as robots grow
//! (`aba_by_size`: serial chains of 6, 7, 14 and 28 joints and every robot of `robots/`, with a
//! table of ns per joint at the end, docs/your_robot.md "Cost as robots grow").

#[path = "robots.rs"]
mod robots;

use criterion::{Criterion, criterion_group, criterion_main};
use model::{
    Configuration, Data, Model, ModelOptions, aba, crba, jacobians, nonlinear_effects, rnea,
};
use nalgebra::{DVector, UnitQuaternion, Vector3};
use std::hint::black_box;

fn setup() -> (Model, Data, Configuration, DVector<f64>, DVector<f64>) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/satellite_lwr.urdf");
    let model = Model::from_urdf_file(path, &ModelOptions::accepting(&[model::PAPER_LINK_4]))
        .expect("robot loads");
    let data = Data::new(&model);
    let cfg = Configuration {
        base_pos: Vector3::new(0.1, -0.2, 0.3),
        base_quat: UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
        q: DVector::from_column_slice(&[0.1, 0.6, -0.2, -1.1, 0.3, 0.7, -0.4]),
    };
    let nu = DVector::from_fn(model.nv(), |i, _| 0.1 * (i as f64 - 6.0));
    let f = DVector::from_fn(model.nv(), |i, _| 2.0 - 0.3 * i as f64);
    (model, data, cfg, nu, f)
}

fn bench(c: &mut Criterion) {
    let (model, mut data, cfg, nu, f) = setup();
    c.bench_function("aba", |b| {
        b.iter(|| {
            aba(
                &model,
                &mut data,
                black_box(&cfg),
                black_box(&nu),
                black_box(&f),
            )[0]
        })
    });
    c.bench_function("crba", |b| {
        b.iter(|| crba(&model, &mut data, black_box(&cfg))[(0, 6)])
    });
    let a = f.clone();
    c.bench_function("rnea", |b| {
        b.iter(|| {
            rnea(
                &model,
                &mut data,
                black_box(&cfg),
                black_box(&nu),
                black_box(&a),
            )[0]
        })
    });
    c.bench_function("nonlinear_effects", |b| {
        b.iter(|| nonlinear_effects(&model, &mut data, black_box(&cfg), black_box(&nu))[0])
    });
    c.bench_function("forward_kinematics", |b| {
        b.iter(|| model::forward_kinematics(&model, &mut data, black_box(&cfg)))
    });
    c.bench_function("jacobians", |b| {
        b.iter(|| jacobians(&model, &mut data, black_box(&cfg)))
    });
    // Forward dynamics the other way: CRBA + RNEA + Cholesky (allocates, for comparison only).
    c.bench_function("crba_cholesky_forward_dynamics", |b| {
        b.iter(|| {
            let h = crba(&model, &mut data, black_box(&cfg)).clone();
            let rhs = &f - nonlinear_effects(&model, &mut data, &cfg, &nu);
            h.cholesky().map(|ch| ch.solve(&rhs)[0])
        })
    });
}

/// Measurement samples per robot of `aba_by_size`; the table averages over them.
const SIZE_SAMPLES: usize = 50;

fn by_size(c: &mut Criterion) {
    let mut group = c.benchmark_group("aba_by_size");
    let mut rows = Vec::new();
    for robot in robots::robots() {
        let model = &robot.model;
        let mut data = Data::new(model);
        let (cfg, nu, f) = robots::state(model);
        let samples = robots::Samples::default();
        group.bench_function(robot.name.as_str(), |b| {
            samples.time(b, || {
                black_box(aba(model, &mut data, black_box(&cfg), &nu, &f)[0]);
            })
        });
        rows.push((robot.name.clone(), model.nj(), samples));
    }
    group.finish();
    let measured: Vec<_> = rows
        .iter()
        .filter(|(_, _, s)| s.calls() >= SIZE_SAMPLES)
        .map(|(n, nj, s)| (n.clone(), *nj, s.mean_ns(SIZE_SAMPLES)))
        .collect();
    if !measured.is_empty() {
        println!(
            "\nABA by robot size (mean of criterion's {SIZE_SAMPLES} samples):\n{}",
            robots::table("ABA", &measured)
        );
    }
}

criterion_group!(benches, bench);
criterion_group! {
    name = sizes;
    config = Criterion::default()
        .sample_size(SIZE_SAMPLES)
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = by_size
}
criterion_main!(benches, sizes);
