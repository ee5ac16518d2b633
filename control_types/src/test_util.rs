//! Test helpers. nalgebra 0.35 implements `approx` 0.5 traits, not the workspace's `approx`
//! 0.7, so matrices are compared entry-wise here.

use nalgebra::{Dim, Matrix, RawStorage};

/// Asserts equal shapes and entries within `eps` (absolute).
#[track_caller]
pub fn assert_close_impl<R1, C1, S1, R2, C2, S2>(
    a: &Matrix<f64, R1, C1, S1>,
    b: &Matrix<f64, R2, C2, S2>,
    eps: f64,
) where
    R1: Dim,
    C1: Dim,
    S1: RawStorage<f64, R1, C1>,
    R2: Dim,
    C2: Dim,
    S2: RawStorage<f64, R2, C2>,
{
    assert_eq!(a.shape(), b.shape(), "shape mismatch");
    for (i, (x, y)) in a.iter().zip(b.iter()).enumerate() {
        assert!((x - y).abs() <= eps, "entry {i}: {x} vs {y} (eps {eps})");
    }
}

/// `assert_close!(a, b, eps)` for nalgebra matrices/vectors of `f64`.
#[macro_export]
macro_rules! assert_close {
    ($a:expr, $b:expr, $eps:expr) => {
        $crate::test_util::assert_close_impl(&$a, &$b, $eps)
    };
}
