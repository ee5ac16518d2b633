use nalgebra::{Matrix3, Vector3};

/// The cross-product matrix `[a]x`, so that `skew(a) * b == a.cross(b)`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// `[a]x [a]x = a a^T - |a|^2 I`, used by the parallel-axis theorem.
#[inline]
pub fn skew_squared(a: &Vector3<f64>) -> Matrix3<f64> {
    a * a.transpose() - Matrix3::identity() * a.norm_squared()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skew_is_cross_product() {
        let a = Vector3::new(0.3, -1.2, 2.0);
        let b = Vector3::new(-0.7, 0.4, 0.9);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
        assert!((skew_squared(&a) - skew(&a) * skew(&a)).norm() < 1e-14);
    }
}
