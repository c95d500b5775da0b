//! The aerodynamic-operator seam: what every aeroelastic solver (p-k, k, the Roger fit) asks of an
//! aerodynamic theory, so that a new theory is added by implementing [`AeroOperator`], never by
//! touching the solvers.
//!
//! An operator is built for one flight Mach number (a compressible theory tabulates its influence
//! coefficients per Mach) in one basis T (n × r; the modal basis Φ in the flutter solvers). It
//! gives the generalized aerodynamic matrix of the equation of motion
//!
//! ```text
//! M q̈ + C q̇ + K q + A(iω; ρ, U) q = 0,   i.e. f_a = −A q   (harmonic motion q = q̂ e^{iωt}),
//! ```
//!
//! projected as Tᵀ A T, with the reduced frequency k = ω b_ref / U on the operator's one
//! reference semichord b_ref. By the sign convention of [`super::strip`], A enters the solvers as
//! `K + A` (p-k: `p² I + p(Ĉ + A_I/ω) + Ω² + A_R`): the static part of A at k = 0 per ρU² is the
//! aerodynamic stiffness K̂ of the divergence problem (K + ρU² K̂) q = 0.

use faer::{Mat, c64};

/// The aerodynamic operator of one theory, in one basis, at one Mach number.
pub trait AeroOperator: Send + Sync {
    /// The theory, for reports and JSON (`"strip/unsteady"`, `"dlm"`).
    fn theory_name(&self) -> String;
    /// Basis dimension r (the number of modes in a modal basis).
    fn dim(&self) -> usize;
    /// The reference semichord b_ref (m) of the reduced frequency k = ω b_ref / U.
    fn b_ref_m(&self) -> f64;
    /// The flight Mach number the operator was built for.
    fn mach(&self) -> f64;
    /// A(iω) in the basis (r × r) at density ρ (kg/m³), speed U (m/s) and ω (rad/s).
    fn evaluate(&self, rho_kg_m3: f64, speed_m_s: f64, omega_rad_s: f64) -> Mat<c64>;
    /// A(iω) or an input error where the theory has no value (a doublet-lattice table that does
    /// not reach k = ω b_ref/U). The solvers call this one; the default is [`Self::evaluate`],
    /// which cannot fail (strip theory is defined at every k).
    fn try_evaluate(
        &self,
        rho_kg_m3: f64,
        speed_m_s: f64,
        omega_rad_s: f64,
    ) -> Result<Mat<c64>, crate::error::Error> {
        Ok(self.evaluate(rho_kg_m3, speed_m_s, omega_rad_s))
    }
    /// A(iω) and its slope dA/dω at fixed ρ and U: the p-k solver's Newton Jacobian needs it,
    /// since ω = Im p moves with the root (without it Newton converges only linearly, at the
    /// rate |∂p/∂ω|, which approaches 1 where a pair of roots meets the real axis). The
    /// default is the central difference (A(ω + h) − A(ω − h))/2h with h = 1e-5 ω (truncation
    /// h²|A‴|/6 and round-off ε|A|/h both ~1e-10 of the slope for an operator smooth on the
    /// scale of ω), one-sided where one neighbour has no value (the end of a table): the slope
    /// only sets how fast Newton converges, never the root it converges to. Theories with an
    /// analytic slope override it (strip theory: dC/dk in closed form; the doublet lattice:
    /// the derivative of its spline in k).
    fn try_evaluate_with_slope(
        &self,
        rho_kg_m3: f64,
        speed_m_s: f64,
        omega_rad_s: f64,
    ) -> Result<(Mat<c64>, Mat<c64>), crate::error::Error> {
        let a = self.try_evaluate(rho_kg_m3, speed_m_s, omega_rad_s)?;
        let h = 1e-5 * omega_rad_s.abs().max(1e-6);
        let hi = self
            .try_evaluate(rho_kg_m3, speed_m_s, omega_rad_s + h)
            .ok();
        let lo = self
            .try_evaluate(rho_kg_m3, speed_m_s, omega_rad_s - h)
            .ok();
        let (x1, x0, dw) = match (hi, lo) {
            (Some(x1), Some(x0)) => (x1, x0, 2.0 * h),
            (Some(x1), None) => (x1, a.clone(), h),
            (None, Some(x0)) => (a.clone(), x0, h),
            (None, None) => return Ok((a.clone(), Mat::zeros(a.nrows(), a.ncols()))),
        };
        let slope = Mat::from_fn(a.nrows(), a.ncols(), |i, j| (x1[(i, j)] - x0[(i, j)]) / dw);
        Ok((a, slope))
    }
    /// The reduced frequencies the operator is defined on, when it is tabulated (the doublet
    /// lattice); `None` for every k (strip theory).
    fn k_range(&self) -> Option<(f64, f64)> {
        None
    }
    /// The steady aerodynamic stiffness per ρU² (k → 0): Re A(0) at ρ = U = 1.
    fn static_stiffness_per_rho_u2(&self) -> Mat<f64> {
        let a = self.evaluate(1.0, 1.0, 0.0);
        Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)].re)
    }
}

/// Largest flight Mach number of the subsonic theories (the doublet lattice's kernel is subsonic;
/// strip theory is incompressible and says so for M > 0).
pub const MAX_MACH: f64 = 0.95;

#[cfg(test)]
mod tests {
    use super::*;

    /// A(ω) = ω³ B on ω ≤ 2 (a table ending there): the default slope is 3ω² B to the central
    /// difference's h² = 1e-10 ω², and one-sided at the end (error 3ωh = 3e-5 ω² there).
    struct Cubic;
    impl AeroOperator for Cubic {
        fn theory_name(&self) -> String {
            "cubic".into()
        }
        fn dim(&self) -> usize {
            2
        }
        fn b_ref_m(&self) -> f64 {
            1.0
        }
        fn mach(&self) -> f64 {
            0.0
        }
        fn evaluate(&self, _: f64, _: f64, w: f64) -> Mat<c64> {
            Mat::from_fn(2, 2, |i, j| {
                c64::new(w.powi(3) * (1 + i) as f64, j as f64 * w.powi(3))
            })
        }
        fn try_evaluate(&self, r: f64, u: f64, w: f64) -> Result<Mat<c64>, crate::error::Error> {
            if w > 2.0 {
                return Err(crate::error::Error::input("k", "outside the table"));
            }
            Ok(self.evaluate(r, u, w))
        }
    }

    #[test]
    fn default_slope_is_a_difference_one_sided_at_the_end() {
        for (w, tol) in [(0.5, 1e-8), (1.3, 1e-8), (2.0, 1e-4)] {
            let (a, d) = Cubic.try_evaluate_with_slope(1.0, 1.0, w).unwrap();
            let exact = Cubic.evaluate(1.0, 1.0, w);
            for i in 0..2 {
                for j in 0..2 {
                    assert_eq!(a[(i, j)], exact[(i, j)]);
                    let want = exact[(i, j)] * (3.0 / w);
                    let err = (d[(i, j)] - want).norm() / want.norm().max(1e-300);
                    assert!(
                        err < tol || want.norm() == 0.0,
                        "ω {w} [{i},{j}]: {err:.1e}"
                    );
                }
            }
        }
    }
}
