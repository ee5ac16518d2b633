//! The start pose `launcher init` writes (`[initial] q_rad`): inside the joint limits with a
//! margin, and as far from a singularity as a deterministic search finds.
//!
//! How it is picked:
//! 1. the box: each joint's URDF limits shrunk by [`MARGIN`] of the range at both ends; a
//!    joint without limits (continuous) or with a range wider than a turn gets `[-π, π]` so
//!    shrunk;
//! 2. [`SAMPLES`] joint vectors drawn uniformly in the box from a fixed seed (SplitMix64:
//!    the same numbers on every host), plus the box's centre; the one with the largest
//!    manipulability `w` (`crate::manipulability`) is kept;
//! 3. local refinement: coordinate search from it (each joint ± a step, kept when `w` grows,
//!    the step halved when no joint improves), inside the box, down to [`MIN_STEP_RAD`].
//!
//! Every step is a fixed sequence of floating-point operations: the same robot gives the same
//! pose, bit for bit. Self-collision and collision with the base are not checked (the
//! dynamics have no geometry); look at the pose in the viewer.

use crate::manipulability::manipulability;
use model::{Data, Model};
use std::f64::consts::PI;

/// Fraction of each joint's range kept free at both ends.
pub const MARGIN: f64 = 0.1;
/// Random samples before the refinement.
pub const SAMPLES: usize = 2000;
/// The seed of the samples.
pub const SEED: u64 = 0x005e_ed25;
/// The refinement stops when its step is below this (rad).
pub const MIN_STEP_RAD: f64 = 1e-4;

/// The pose found and how good it is.
#[derive(Clone, Debug, PartialEq)]
pub struct StartPose {
    /// Joint angles (rad), the model's joint order.
    pub q_rad: Vec<f64>,
    /// `w` at `q_rad`.
    pub manipulability: f64,
    /// The best `w` among the samples, before the refinement.
    pub sampled_manipulability: f64,
    /// The box searched: `(lower, upper)` per joint (rad).
    pub bounds: Vec<(f64, f64)>,
}

/// The search box of one joint: its limits, or a turn for an unlimited joint, shrunk by
/// [`MARGIN`] of the range at both ends.
pub fn joint_box((lower, upper): (f64, f64)) -> (f64, f64) {
    let (lo, hi) = if lower.is_finite() && upper.is_finite() && upper - lower <= 2.0 * PI {
        (lower, upper)
    } else {
        (-PI, PI)
    };
    let m = MARGIN * (hi - lo);
    (lo + m, hi - m)
}

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny generator whose stream is fixed by its seed.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), 53 bits.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The start pose of `model` (see the module's text).
pub fn start_pose(model: &Model) -> StartPose {
    let bounds: Vec<(f64, f64)> = model.joint_limits.iter().copied().map(joint_box).collect();
    let mut data = Data::new(model);
    let mut w = |q: &[f64]| manipulability(model, &mut data, q);
    let mut best: Vec<f64> = bounds.iter().map(|(lo, hi)| 0.5 * (lo + hi)).collect();
    let mut best_w = w(&best);
    let mut rng = SplitMix64(SEED);
    let mut q = best.clone();
    for _ in 0..SAMPLES {
        for (qi, (lo, hi)) in q.iter_mut().zip(&bounds) {
            *qi = lo + (hi - lo) * rng.unit();
        }
        let wq = w(&q);
        if wq > best_w {
            best_w = wq;
            best.copy_from_slice(&q);
        }
    }
    let sampled = best_w;
    // Coordinate search, the step a fraction of each joint's box.
    let mut step = 0.05;
    while step * PI >= MIN_STEP_RAD {
        let mut improved = false;
        for i in 0..best.len() {
            let (lo, hi) = bounds[i];
            let h = step * (hi - lo);
            for dir in [1.0, -1.0] {
                let mut trial = best.clone();
                trial[i] = (best[i] + dir * h).clamp(lo, hi);
                let wt = w(&trial);
                if wt > best_w {
                    best_w = wt;
                    best = trial;
                    improved = true;
                    break;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    StartPose {
        q_rad: best,
        manipulability: best_w,
        sampled_manipulability: sampled,
        bounds,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_keeps_the_margin_and_gives_a_continuous_joint_a_turn() {
        let (lo, hi) = joint_box((-1.0, 1.0));
        assert!((lo + 0.8).abs() < 1e-15 && (hi - 0.8).abs() < 1e-15);
        let (lo, hi) = joint_box((f64::NEG_INFINITY, f64::INFINITY));
        assert!((lo + 0.8 * PI).abs() < 1e-12 && (hi - 0.8 * PI).abs() < 1e-12);
        // Kinova's joint 2: [0.82, 5.46], wider than pi but narrower than a turn: kept.
        let (lo, _) = joint_box((0.82, 5.46));
        assert!(lo > 0.82);
    }

    #[test]
    fn the_generator_is_the_published_splitmix64() {
        // First outputs for seed 0 (the reference implementation's).
        let mut r = SplitMix64(0);
        assert_eq!(r.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(r.next_u64(), 0x6e78_9e6a_a1b9_65f4);
    }
}
