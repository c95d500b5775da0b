//! Shape comparison by the modal assurance criterion.

use faer::{Mat, MatRef};

/// Modal assurance criterion MAC(a_i, b_j) = (a_iᵀ b_j)² / ((a_iᵀ a_i)(b_jᵀ b_j)) for every pair of
/// columns: 1 for parallel shapes, 0 for orthogonal ones.
pub fn mac(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    assert_eq!(a.nrows(), b.nrows(), "MAC needs shapes over the same DoFs");
    let ab = a.transpose() * b;
    let aa: Vec<f64> = (0..a.ncols()).map(|i| a.col(i).squared_norm_l2()).collect();
    let bb: Vec<f64> = (0..b.ncols()).map(|j| b.col(j).squared_norm_l2()).collect();
    Mat::from_fn(a.ncols(), b.ncols(), |i, j| {
        let d = aa[i] * bb[j];
        if d == 0.0 {
            0.0
        } else {
            ab[(i, j)] * ab[(i, j)] / d
        }
    })
}
