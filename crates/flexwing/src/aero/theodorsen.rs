//! Theodorsen's function C(k) = H₁⁽²⁾(k) / (H₁⁽²⁾(k) + i H₀⁽²⁾(k)), H_n⁽²⁾ = J_n − i Y_n
//! (Theodorsen 1935, NACA Report 496), with the Bessel functions of `libm` (FreeBSD msun).

use faer::c64;

/// C(k) = F(k) + i G(k); C(0) = 1 (the steady limit), C(∞) = 1/2.
pub fn theodorsen(k: f64) -> c64 {
    theodorsen_with_slope(k).0
}

/// C(k) and its derivative dC/dk. With H₀′ = −H₁ and H₁′ = H₀ − H₁/k (the recurrences of the
/// Hankel functions, Abramowitz & Stegun 9.1.27) the quotient rule gives
///
/// ```text
/// dC/dk = [H₁′(H₁ + iH₀) − H₁(H₁′ + iH₀′)] / (H₁ + iH₀)² = i (H₀² + H₁² − H₀H₁/k) / (H₁ + iH₀)²
/// ```
///
/// evaluated as i (g² + C² − gC/k) with g = H₀/(H₁ + iH₀), whose terms stay finite as k → 0
/// (H₁ ~ 2i/(πk); dC/dk itself grows like ln k).
///
/// Below k = 1e-100 C is its steady limit 1 and the slope 0: the jump there,
/// |1 − C(k)| ≈ k(π/2 + |ln k|) < 1e-97, is far below round-off, where (H₁ + iH₀)'s squared
/// modulus would overflow. (A cut-off at a k of practical size leaves a step in C where the
/// p-k iteration of a real root crossing zero at divergence has no fixed point.)
pub fn theodorsen_with_slope(k: f64) -> (c64, c64) {
    if k < 1e-100 {
        return (c64::new(1.0, 0.0), c64::new(0.0, 0.0));
    }
    let h1 = c64::new(libm::j1(k), -libm::y1(k));
    let h0 = c64::new(libm::j0(k), -libm::y0(k));
    let i = c64::new(0.0, 1.0);
    let d = h1 + i * h0;
    let c = h1 / d;
    let g = h0 / d;
    let slope = i * (g * g + c * c - g * c / k);
    (c, slope)
}

/// Which unsteady model the strip theory uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Theory {
    /// Theodorsen: C(k) and the apparent-mass terms.
    Unsteady,
    /// C(k) = 1 with the apparent-mass terms.
    QuasiSteady,
    /// C(k) = 1, no apparent-mass and no rate terms: lift and moment from the twist only.
    Steady,
}

impl Theory {
    /// `unsteady`, `quasi_steady`, `steady`.
    pub fn name(self) -> &'static str {
        match self {
            Theory::Unsteady => "unsteady",
            Theory::QuasiSteady => "quasi_steady",
            Theory::Steady => "steady",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

    /// The closed-form dC/dk against a central difference of C (step 1e-5 k: truncation
    /// ~1e-10 k²|C‴|, round-off ε/1e-5 k ~ 1e-11/k of |C|), from k = 1e-4 to 10; below, where the
    /// difference loses Re C′ to round-off, against the small-k expansion
    /// C ≈ 1 − (π/2)k + i k(ln(k/2) + γ), i.e. C′ ≈ −π/2 + i(ln(k/2) + γ + 1), whose next terms
    /// are O(k ln²k).
    #[test]
    fn slope_matches_central_difference() {
        for &k in &[1e-4, 1e-3, 0.01, 0.05, 0.1, 0.3, 0.5, 1.0, 2.0, 5.0, 10.0] {
            let h = 1e-5 * k;
            let fd = (theodorsen(k + h) - theodorsen(k - h)) / (2.0 * h);
            let (_, exact) = theodorsen_with_slope(k);
            let err = (fd - exact).norm() / exact.norm();
            assert!(err < 1e-7, "k = {k}: dC/dk {exact} vs {fd} ({err:.1e})");
        }
        for &k in &[1e-12, 1e-9] {
            let (_, exact) = theodorsen_with_slope(k);
            let series = c64::new(
                -std::f64::consts::FRAC_PI_2,
                (k / 2.0).ln() + EULER_GAMMA + 1.0,
            );
            let err = (series - exact).norm() / exact.norm();
            assert!(err < 1e-6, "k = {k}: dC/dk {exact} vs {series} ({err:.1e})");
        }
    }

    /// C is continuous down to k = 1e-100 (no step at a practical k): scipy's hankel2 values at
    /// k = 1e-12 and 1e-9 within 1e-15, and Im C = k(ln(k/2) + γ) to 1e-9 at 1e-20..1e-90 (Re C
    /// rounds to 1 there).
    #[test]
    fn continuous_towards_the_steady_limit() {
        // C from scipy.special.hankel2: k, 1 − Re C, −Im C.
        for (k, re, im) in [
            (1e-12, 1.570854557542134e-12, 2.774695263149979e-11),
            (1e-9, 1.570796714922551e-09, 2.0839197287136555e-08),
        ] {
            let c = theodorsen(k);
            let err = (c - c64::new(1.0 - re, -im)).norm();
            assert!(err < 1e-15, "k = {k}: C = {c} ({err:.1e})");
        }
        for &k in &[1e-90, 1e-50, 1e-20] {
            let c = theodorsen(k);
            let series = k * ((k / 2.0).ln() + EULER_GAMMA);
            assert!(c.re == 1.0, "k = {k}: Re C = {}", c.re);
            assert!(
                (c.im / series - 1.0).abs() < 1e-9,
                "k = {k}: Im C = {:e}, {series:e}",
                c.im
            );
        }
    }
}
