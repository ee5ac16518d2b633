//! Joint torques from the Cartesian wrench by the transposed Jacobian, eq. (7).

use crate::error::ShapeError;
use nalgebra::{Dim, Matrix, RawStorage, Vector6};

/// `τ = J_mᵀ F_m` (eq. 7), written into `tau` without allocating.
///
/// `j_m` is the 6 × n manipulator Jacobian of eq. (2) (rows `[v; ω]`, world frame, same
/// reference point as `F_m`), of any storage: `&DMatrix`, `&DMatrixView`, or a fixed-size
/// matrix. `tau.len()` must equal n; otherwise a [`ShapeError`] is returned and `tau` is left
/// untouched. `F_m` is the wrench `[f; n]` (world) the arm should exert on the end-effector.
pub fn transpose_jacobian_torque<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    j_m: &Matrix<f64, R, C, S>,
    f_m: &Vector6<f64>,
    tau: &mut [f64],
) -> Result<(), ShapeError> {
    let (rows, cols) = j_m.shape();
    if rows != 6 || cols != tau.len() {
        return Err(ShapeError {
            rows,
            cols,
            tau_len: tau.len(),
        });
    }
    for (i, t) in tau.iter_mut().enumerate() {
        *t = j_m
            .column(i)
            .iter()
            .zip(f_m.iter())
            .map(|(j, f)| j * f)
            .sum();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DMatrixView, DVector, SMatrix};

    fn jac(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(6, n, |r, c| ((r * 7 + c * 3) % 11) as f64 * 0.1 - 0.4)
    }

    #[test]
    fn matches_dense_transpose_product() {
        let j = jac(7);
        let f = Vector6::new(1.0, -2.0, 0.5, 0.1, 0.2, -0.3);
        let mut tau = [0.0; 7];
        transpose_jacobian_torque(&j, &f, &mut tau).unwrap();
        let fd = DVector::from_column_slice(f.as_slice());
        let expected = j.transpose() * fd;
        assert_close!(DVector::from_column_slice(&tau), expected, 1e-14);
        // Views and fixed-size matrices are accepted too.
        let mut tau2 = [0.0; 7];
        let view: DMatrixView<f64> = j.view((0, 0), (6, 7));
        transpose_jacobian_torque(&view, &f, &mut tau2).unwrap();
        assert_eq!(tau, tau2);
        let js: SMatrix<f64, 6, 7> = SMatrix::from_fn(|r, c| j[(r, c)]);
        let mut tau3 = [0.0; 7];
        transpose_jacobian_torque(&js, &f, &mut tau3).unwrap();
        assert_eq!(tau, tau3);
    }

    #[test]
    fn shape_mismatch_is_an_error() {
        let f = Vector6::zeros();
        let mut tau = [9.0; 6];
        let e = transpose_jacobian_torque(&jac(7), &f, &mut tau).unwrap_err();
        assert_eq!(
            e,
            ShapeError {
                rows: 6,
                cols: 7,
                tau_len: 6
            }
        );
        assert_eq!(tau, [9.0; 6]);
        let j5 = DMatrix::<f64>::zeros(5, 6);
        assert!(transpose_jacobian_torque(&j5, &f, &mut tau).is_err());
    }
}
