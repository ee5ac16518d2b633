//! One RK4 plant step (four ABA calls and the configuration updates) on the paper's robot.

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

criterion_group!(benches, bench);
criterion_main!(benches);
