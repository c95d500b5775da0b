//! Linear-quadratic control and model reduction on [`StateSpace`] systems (issue 14, the
//! numerical foundation of flutter suppression): matrix equations, LQ gains, balanced reduction.
//!
//! - [`riccati`]: the matrix sign function (Newton iteration with determinant scaling; Roberts
//!   1971/1980, Byers 1987, Kenney & Laub 1995), the Lyapunov equation [`lyap`], the
//!   continuous algebraic Riccati equation [`care`] (sign of the Hamiltonian, then
//!   Newton–Kleinman refinement) and the discrete one [`dare`] (structure-preserving doubling);
//! - [`lq`]: [`lqr`], [`lqe`] (python-control's conventions) and the [`lqg`] compensator;
//! - [`design`]: the LQG design problem posed on transfer functions only
//!   ([`synthesize_lqg`]: outputs scaled by their steady-state gains, no state weight), so that
//!   the compensator does not depend on the plant's realisation;
//! - [`reduce`]: balanced truncation and residualization by the square-root method (Moore 1981;
//!   Tombs & Postlethwaite 1987), with the unstable part split off and kept, and the H∞ error
//!   on a frequency grid ([`hinf_error_on_grid`]).
//!
//! Every solution is checked before it is returned: a relative residual above
//! [`RESIDUAL_TOLERANCE`] is an error, never a silent inaccurate answer; so is a Riccati
//! solution that does not stabilise. Shapes are checked and reported as [`Error::Input`] naming
//! the argument (`a`, `b`, `q`, `r`, …); no input panics.
//!
//! [`StateSpace`]: crate::statespace::StateSpace
//! [`Error::Input`]: crate::Error::Input

pub mod design;
pub mod lq;
pub mod reduce;
pub mod riccati;

pub use design::{LqgProblem, LqgSynthesis, OutputScale, output_scales, synthesize_lqg};
pub use lq::{lqe, lqg, lqr};
pub use reduce::{
    Reduction, balanced_residualization, balanced_truncation, hankel_singular_values,
    hinf_error_on_grid,
};
pub use riccati::{Riccati, care, dare, lyap, matrix_sign};

use faer::Mat;

use crate::error::Error;

/// Largest relative residual a returned solution may have (issue 14: ≤ 1e-10).
pub const RESIDUAL_TOLERANCE: f64 = 1e-10;

/// Frobenius norm.
pub(crate) fn fro(a: &Mat<f64>) -> f64 {
    a.norm_l2()
}

pub(crate) fn transpose(a: &Mat<f64>) -> Mat<f64> {
    a.transpose().to_owned()
}

pub(crate) fn symmetrize(a: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

pub(crate) fn scaled(a: &Mat<f64>, s: f64) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| s * a[(i, j)])
}

pub(crate) fn all_finite(a: &Mat<f64>) -> bool {
    (0..a.ncols()).all(|j| (0..a.nrows()).all(|i| a[(i, j)].is_finite()))
}

/// `Error::Input` for argument `field`.
pub(crate) fn bad(field: &str, message: impl Into<String>) -> Error {
    Error::input(field, message)
}

/// Checks `m` is `rows × cols` and finite.
pub(crate) fn check_shape(
    field: &str,
    m: &Mat<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), Error> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(bad(
            field,
            format!("is {}×{}, expected {rows}×{cols}", m.nrows(), m.ncols()),
        ));
    }
    if !all_finite(m) {
        return Err(bad(field, "has a NaN or infinite entry"));
    }
    Ok(())
}

/// Checks `m` is `n × n`, finite and symmetric to a relative 1e-8 (the round-off of forming
/// G Q Gᵀ is far below that), and returns its symmetric part.
pub(crate) fn check_symmetric(field: &str, m: &Mat<f64>, n: usize) -> Result<Mat<f64>, Error> {
    check_shape(field, m, n, n)?;
    let s = symmetrize(m);
    let asym = fro(&(m - &s));
    if asym > 1e-8 * fro(m).max(f64::MIN_POSITIVE) {
        return Err(bad(
            field,
            format!("is not symmetric (‖M − Mᵀ‖_F / 2 = {asym:.3e})"),
        ));
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::statespace::StateSpace;

    fn m(rows: &[&[f64]]) -> Mat<f64> {
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    }

    #[test]
    fn lyap_scalar_and_unstable_refused() {
        let x = lyap(&m(&[&[-2.0]]), &m(&[&[4.0]])).unwrap();
        assert!((x[(0, 0)] - 1.0).abs() < 1e-14);
        let e = lyap(&m(&[&[1.0, 0.0], &[0.0, -1.0]]), &Mat::identity(2, 2)).unwrap_err();
        assert!(matches!(&e, Error::Input(ie) if ie.field == "a"), "{e}");
        let e = lyap(&m(&[&[0.0, 1.0], &[-1.0, 0.0]]), &Mat::identity(2, 2)).unwrap_err();
        assert!(
            matches!(e, Error::Singular { .. } | Error::NoConvergence { .. }),
            "{e}"
        );
    }

    #[test]
    fn care_double_integrator() {
        // ẍ = u, Q = I, R = 1: X = [[√3, 1], [1, √3]], K = [1, √3].
        let a = m(&[&[0.0, 1.0], &[0.0, 0.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let r = care(&a, &b, &Mat::identity(2, 2), &m(&[&[1.0]]), None).unwrap();
        let s3 = 3f64.sqrt();
        assert!((r.x[(0, 0)] - s3).abs() < 1e-12 && (r.x[(0, 1)] - 1.0).abs() < 1e-12);
        assert!((r.k[(0, 1)] - s3).abs() < 1e-12, "{:?}", r.k);
        assert!(r.residual <= 1e-14, "{}", r.residual);
        let d = dare(
            &m(&[&[1.0, 0.1], &[0.0, 1.0]]),
            &m(&[&[0.005], &[0.1]]),
            &Mat::identity(2, 2),
            &m(&[&[1.0]]),
            None,
        )
        .unwrap();
        assert!(d.poles.iter().all(|l| l.norm() < 1.0));
    }

    #[test]
    fn unstabilisable_pair_refused() {
        // The unstable mode x₁ (λ = 1) does not see u.
        let a = m(&[&[1.0, 0.0], &[0.0, -1.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let e = care(&a, &b, &Mat::identity(2, 2), &m(&[&[1.0]]), None).unwrap_err();
        assert!(
            matches!(&e, Error::Input(ie) if ie.field == "b" && ie.message.contains("not stabilisable")),
            "{e}"
        );
        let e = dare(
            &m(&[&[2.0, 0.0], &[0.0, 0.5]]),
            &b,
            &Mat::identity(2, 2),
            &m(&[&[1.0]]),
            None,
        )
        .unwrap_err();
        assert!(matches!(&e, Error::Input(ie) if ie.field == "b"), "{e}");
    }

    #[test]
    fn imaginary_axis_hamiltonian_refused() {
        // An undamped oscillator with Q = 0: the modes ±i are unobservable from Q, so the
        // Hamiltonian keeps them on the imaginary axis; no stabilising solution.
        let a = m(&[&[0.0, 1.0], &[-1.0, 0.0]]);
        let b = m(&[&[0.0], &[1.0]]);
        let e = care(&a, &b, &Mat::zeros(2, 2), &m(&[&[1.0]]), None).unwrap_err();
        assert!(
            matches!(&e, Error::Singular { stage, detail } if stage == "care" && detail.contains("imaginary axis")),
            "{e}"
        );
    }

    #[test]
    fn bad_shapes_and_weights_are_typed() {
        let a = Mat::<f64>::identity(2, 2);
        let b = Mat::<f64>::zeros(3, 1);
        let e = care(&a, &b, &Mat::identity(2, 2), &m(&[&[1.0]]), None).unwrap_err();
        assert!(matches!(&e, Error::Input(ie) if ie.field == "b"), "{e}");
        let b = m(&[&[1.0], &[1.0]]);
        let e = care(&a, &b, &Mat::identity(2, 2), &m(&[&[-1.0]]), None).unwrap_err();
        assert!(matches!(&e, Error::Input(ie) if ie.field == "r"), "{e}");
        let e = care(&a, &b, &m(&[&[1.0, 2.0], &[0.0, 1.0]]), &m(&[&[1.0]]), None).unwrap_err();
        assert!(matches!(&e, Error::Input(ie) if ie.field == "q"), "{e}");
        let e = lyap(&Mat::zeros(2, 3), &Mat::identity(2, 2)).unwrap_err();
        assert!(matches!(&e, Error::Input(ie) if ie.field == "a"), "{e}");
        let e = lqe(
            &a,
            &b,
            &m(&[&[1.0, 0.0]]),
            &m(&[&[1.0]]),
            &m(&[&[0.0]]),
            None,
        )
        .unwrap_err();
        assert!(matches!(&e, Error::Input(ie) if ie.field == "rn"), "{e}");
    }

    #[test]
    fn reduction_of_an_unstable_system_keeps_the_unstable_mode() {
        let a = m(&[
            &[0.5, 0.0, 0.0, 0.0],
            &[0.0, -1.0, 0.0, 0.0],
            &[0.0, 0.0, -10.0, 0.0],
            &[1.0, 0.0, 0.0, -100.0],
        ]);
        let sys = StateSpace {
            a,
            b: m(&[&[1.0], &[1.0], &[1.0], &[1.0]]),
            c: m(&[&[1.0, 1.0, 1.0, 1.0]]),
            d: m(&[&[0.0]]),
            dt: 0.0,
            states: (0..4).map(|i| format!("x{i}")).collect(),
            inputs: vec!["u".into()],
            outputs: vec!["y".into()],
        };
        let r = balanced_truncation(&sys, 3).unwrap();
        assert_eq!(r.unstable, 1);
        assert_eq!(r.system.states, ["bt.1", "bt.2", "bt.unstable.1"]);
        let grid: Vec<f64> = (0..200)
            .map(|i| 10f64.powf(-2.0 + 5.0 * i as f64 / 199.0))
            .collect();
        let (e, _) = hinf_error_on_grid(&sys, &r.system, &grid).unwrap();
        assert!(e <= r.bound * (1.0 + 1e-9) && e > 0.0, "{e} vs {}", r.bound);
        let rr = balanced_residualization(&sys, 3).unwrap();
        let (e, _) = hinf_error_on_grid(&sys, &rr.system, &grid).unwrap();
        assert!(e <= rr.bound * (1.0 + 1e-9), "{e} vs {}", rr.bound);
        let e = balanced_truncation(&sys, 0).unwrap_err();
        assert!(matches!(&e, Error::Input(ie) if ie.field == "order"), "{e}");
    }
}
