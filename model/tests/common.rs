//! Shared helpers for the model tests: the paper's robot and reproducible random states.
#![allow(dead_code)]

use model::{Configuration, Model, ModelOptions};
use nalgebra::{DVector, UnitQuaternion, Vector3};

pub fn urdf_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/satellite_lwr.urdf")
}

pub fn robot() -> Model {
    Model::from_urdf_file(
        urdf_path(),
        &ModelOptions::accepting(&[model::PAPER_LINK_4]),
    )
    .expect("paper robot loads")
}

pub fn robot_with_gravity() -> Model {
    let opts = ModelOptions {
        gravity: Vector3::new(0.0, 0.0, -9.81),
        ..ModelOptions::accepting(&[model::PAPER_LINK_4])
    };
    Model::from_urdf_file(urdf_path(), &opts).expect("paper robot loads")
}

/// A small deterministic generator (SplitMix64), so tests need no RNG crate and repeat exactly.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [-1, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    pub fn vec(&mut self, n: usize, scale: f64) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.unit() * scale)
    }
    pub fn config(&mut self, model: &Model) -> Configuration {
        let axis = Vector3::new(self.unit(), self.unit(), self.unit());
        Configuration {
            base_pos: Vector3::new(self.unit(), self.unit(), self.unit()),
            base_quat: UnitQuaternion::from_scaled_axis(axis * 2.0),
            q: self.vec(model.nj(), 2.0),
        }
    }
}

pub fn rel_err(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}
