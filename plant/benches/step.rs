//! One RK4 plant step (four ABA calls and the configuration updates) on the paper's robot; and
//! as robots grow (`rk4_by_size`: serial chains of 6, 7, 14 and 28 joints and every robot of
//! `robots/`, with a table of ns per joint at the end, docs/your_robot.md "Cost as robots
//! grow").

#[path = "../../model/benches/robots.rs"]
mod robots;

use criterion::{Criterion, criterion_group, criterion_main};
use model::{Data, Model, ModelOptions};
use nalgebra::{DVector, UnitQuaternion};
use plant::{Rk4, RobotState};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/satellite_lwr.urdf");
    let model = Model::from_urdf_file(path, &ModelOptions::accepting(&[model::PAPER_LINK_4]))
        .expect("robot loads");
    let mut data = Data::new(&model);
    let mut rk = Rk4::new(&model);
    let mut s = RobotState::rest(&model);
    s.cfg.base_quat = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5);
    s.cfg.q = DVector::from_column_slice(&[0.1, 0.6, -0.2, -1.1, 0.3, 0.7, -0.4]);
    s.nu = DVector::from_fn(model.nv(), |i, _| 0.01 * (i as f64 - 6.0));
    let start = s.clone();
    let f = DVector::from_fn(model.nv(), |i, _| 0.2 - 0.03 * i as f64);
    c.bench_function("rk4_step", |b| {
        b.iter(|| {
            // Restart now and then so that the state stays where it was measured.
            if s.cfg.q[0].abs() > 10.0 {
                s.copy_from(&start);
            }
            rk.step(&model, &mut data, &mut s, black_box(&f), 1e-3);
        })
    });
}

/// Measurement samples per robot of `rk4_by_size`; the table averages over them.
const SIZE_SAMPLES: usize = 50;

fn by_size(c: &mut Criterion) {
    let mut group = c.benchmark_group("rk4_by_size");
    let mut rows = Vec::new();
    for robot in robots::robots() {
        let model = &robot.model;
        let mut data = Data::new(model);
        let mut rk = Rk4::new(model);
        let (cfg, nu, f) = robots::state(model);
        let mut s = RobotState::rest(model);
        s.cfg = cfg;
        s.nu = nu;
        let start = s.clone();
        let samples = robots::Samples::default();
        group.bench_function(robot.name.as_str(), |b| {
            samples.time(b, || {
                // Restart now and then so that the state stays where it was measured.
                if s.cfg.q[0].abs() > 10.0 {
                    s.copy_from(&start);
                }
                rk.step(model, &mut data, &mut s, black_box(&f), 1e-3);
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
            "\nOne RK4 step by robot size (mean of criterion's {SIZE_SAMPLES} samples):\n{}",
            robots::table("RK4 step", &measured)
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
