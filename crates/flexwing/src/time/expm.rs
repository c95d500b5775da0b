//! Matrix exponential by scaling and squaring with the degree-13 Padé approximant
//! (N. J. Higham, "The scaling and squaring method for the matrix exponential revisited",
//! SIAM J. Matrix Anal. Appl. 26 (2005), Algorithm 2.3), with two safeguards against the
//! overscaling that ruins stiff, non-normal matrices (a fine mesh's physical state matrix has
//! ‖A‖₁ ~ 10¹² while its spectral radius is ~10⁶):
//! - diagonal balancing by powers of two (Parlett & Reinsch 1969, as LAPACK `dgebal` without
//!   permutations), an exact similarity;
//! - the number of squarings from ‖A⁴‖^{1/4} and (‖A⁴‖‖A⁶‖)^{1/10}, bounds of the
//!   ‖A^k‖^{1/k} (k ≥ 8) that govern the Padé truncation error, instead of ‖A‖ (A. H. Al-Mohy
//!   and N. J. Higham, "A new scaling and squaring algorithm for the matrix exponential", SIAM
//!   J. Matrix Anal. Appl. 31 (2009), §4; scipy's `expm` uses the same idea).
//!
//! faer has no expm. Non-finite input and absurd norms are refused instead of looping.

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

/// Most squarings accepted: 2⁶⁰ ≈ 10¹⁸ times the Padé radius. Beyond that the step is longer
/// than 10¹⁸ of the system's fastest time constants, which is not a question double precision
/// can answer (and would cost thousands of dense products).
pub const MAX_SQUARINGS: i32 = 60;

/// Why an exponential was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum ExpmError {
    /// An entry of A is NaN or infinite.
    NonFinite,
    /// The norm needs more than [`MAX_SQUARINGS`] squarings.
    TooStiff { norm_bound: f64, squarings: f64 },
    /// A power of A or the exponential itself overflows double precision.
    Overflow,
}

/// Balancing: D with powers of two such that rows and columns of D⁻¹AD have comparable 1-norms.
fn balance(a: &mut Mat<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut d = vec![1.0; n];
    const RADIX: f64 = 2.0;
    for _sweep in 0..64 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            // An overflowing row or column is left alone (the norm check refuses it after).
            if c == 0.0 || r == 0.0 || !(c + r).is_finite() {
                continue;
            }
            let (mut f, s) = (1.0, c + r);
            let (mut cc, mut rr) = (c, r);
            while cc < rr / RADIX {
                cc *= RADIX;
                rr /= RADIX;
                f *= RADIX;
            }
            while cc >= rr * RADIX {
                cc /= RADIX;
                rr *= RADIX;
                f /= RADIX;
            }
            if (cc + rr) < 0.95 * s {
                converged = false;
                d[i] *= f;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    d
}

/// e^A for a square matrix, or why it was refused.
pub fn expm(a: &Mat<f64>) -> Result<Mat<f64>, ExpmError> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "expm needs a square matrix");
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    if !(0..n).all(|j| (0..n).all(|i| a[(i, j)].is_finite())) {
        return Err(ExpmError::NonFinite);
    }
    let mut a = a.clone();
    let d = balance(&mut a);
    let a2 = &a * &a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let (n1, n4, n6) = (norm1(&a), norm1(&a4), norm1(&a6));
    // ‖A^8‖^{1/8} ≤ ‖A⁴‖^{1/4}, ‖A^10‖^{1/10} ≤ (‖A⁴‖‖A⁶‖)^{1/10}; never above ‖A‖₁.
    let eta = n4.powf(0.25).max((n4 * n6).powf(0.1)).min(n1);
    if !(eta.is_finite() && n1.is_finite() && n4.is_finite() && n6.is_finite()) {
        return Err(ExpmError::Overflow);
    }
    let s_real = if eta > THETA13 {
        (eta / THETA13).log2().ceil()
    } else {
        0.0
    };
    if s_real > MAX_SQUARINGS as f64 {
        return Err(ExpmError::TooStiff {
            norm_bound: eta,
            squarings: s_real,
        });
    }
    let s = s_real as i32;
    let (c1, c2, c4, c6) = (
        0.5f64.powi(s),
        0.25f64.powi(s),
        0.0625f64.powi(s),
        0.015625f64.powi(s),
    );
    let scaled = |m: &Mat<f64>, c: f64| Mat::from_fn(n, n, |i, j| m[(i, j)] * c);
    let (a, a2, a4, a6) = (
        scaled(&a, c1),
        scaled(&a2, c2),
        scaled(&a4, c4),
        scaled(&a6, c6),
    );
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
    // An exponential too large for double precision (an unstable system over a long step).
    if !(0..n).all(|j| (0..n).all(|i| r[(i, j)].is_finite())) {
        return Err(ExpmError::Overflow);
    }
    // Undo the balancing: e^A = D e^{D⁻¹AD} D⁻¹.
    Ok(Mat::from_fn(n, n, |i, j| r[(i, j)] * d[i] / d[j]))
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
            let e = expm(&a).unwrap();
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
        let e = expm(&a).unwrap();
        let want = [[1.0, 2.0, 2.0], [0.0, 1.0, 2.0], [0.0, 0.0, 1.0]];
        for i in 0..3 {
            for j in 0..3 {
                assert!((e[(i, j)] - want[i][j]).abs() < 1e-14);
            }
        }
    }
}
