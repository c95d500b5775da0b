//! Matrix exponential by scaling and squaring with the degree-13 Padé approximant
//! (N. J. Higham, "The scaling and squaring method for the matrix exponential revisited",
//! SIAM J. Matrix Anal. Appl. 26 (2005), Algorithm 2.3). faer has no expm.

use faer::Mat;
use faer::linalg::solvers::Solve;

const B: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];
const THETA13: f64 = 5.371920351148152;

fn norm1(a: &Mat<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

fn lincomb(terms: &[(f64, &Mat<f64>)], identity: f64, n: usize) -> Mat<f64> {
    Mat::from_fn(n, n, |i, j| {
        let mut v: f64 = terms.iter().map(|(c, m)| c * m[(i, j)]).sum();
        if i == j {
            v += identity;
        }
        v
    })
}

/// e^A for a square matrix.
pub fn expm(a: &Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "expm needs a square matrix");
    if n == 0 {
        return Mat::zeros(0, 0);
    }
    let nrm = norm1(a);
    let s = if nrm > THETA13 {
        (nrm / THETA13).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(s);
    let a = Mat::from_fn(n, n, |i, j| a[(i, j)] * scale);
    let a2 = &a * &a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let inner_u = &a6 * lincomb(&[(B[13], &a6), (B[11], &a4), (B[9], &a2)], 0.0, n);
    let u = &a
        * lincomb(
            &[(1.0, &inner_u), (B[7], &a6), (B[5], &a4), (B[3], &a2)],
            B[1],
            n,
        );
    let inner_v = &a6 * lincomb(&[(B[12], &a6), (B[10], &a4), (B[8], &a2)], 0.0, n);
    let v = lincomb(
        &[(1.0, &inner_v), (B[6], &a6), (B[4], &a4), (B[2], &a2)],
        B[0],
        n,
    );
    let p = &v + &u;
    let q = &v - &u;
    let mut r = q.partial_piv_lu().solve(&p);
    for _ in 0..s {
        r = &r * &r;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rotation generator: e^{[0, w; −w, 0] t} = [cos wt, sin wt; −sin wt, cos wt], for norms
    /// that need no scaling and for norms that need many squarings.
    #[test]
    fn exponential_of_rotation_generator_is_rotation() {
        for wt in [0.3, 2.0, 40.0, 1234.5] {
            let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
                (0, 1) => wt,
                (1, 0) => -wt,
                _ => 0.0,
            });
            let e = expm(&a);
            let want = [[wt.cos(), wt.sin()], [-wt.sin(), wt.cos()]];
            for i in 0..2 {
                for j in 0..2 {
                    assert!(
                        (e[(i, j)] - want[i][j]).abs() < 1e-12 * wt.max(1.0),
                        "wt {wt}: e[{i}][{j}] = {} vs {}",
                        e[(i, j)],
                        want[i][j]
                    );
                }
            }
        }
    }

    /// Nilpotent Jordan block: e^{N} = I + N + N²/2 exactly.
    #[test]
    fn exponential_of_nilpotent_is_finite_series() {
        let a = Mat::from_fn(3, 3, |i, j| if j == i + 1 { 2.0 } else { 0.0 });
        let e = expm(&a);
        let want = [[1.0, 2.0, 2.0], [0.0, 1.0, 2.0], [0.0, 0.0, 1.0]];
        for i in 0..3 {
            for j in 0..3 {
                assert!((e[(i, j)] - want[i][j]).abs() < 1e-14);
            }
        }
    }
}
