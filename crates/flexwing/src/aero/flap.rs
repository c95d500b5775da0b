//! Theodorsen's trailing-edge flap theory (Theodorsen 1935, NACA Report 496): the T-functions of
//! the hinge position c (semichords aft of mid-chord) and the flap's lift and moment about the
//! elastic axis per unit span, for the flap angle β (positive trailing edge down):
//!
//! ```text
//! L_β = ρb²(−U T₄ β̇ − b T₁ β̈) + a₀ρUb C(k) Q_β
//! M_β = −ρb²[(T₄ + T₁₀)U² β + (T₁ − T₈ − (c − a)T₄ + ½T₁₁) U b β̇ − (T₇ + (c − a)T₁) b² β̈]
//!       + a₀ρUb² (a + ½) C(k) Q_β,          Q_β = T₁₀ U β / π + b T₁₁ β̇ / (2π)
//! ```
//! (lift up, moment nose-up; with a₀ = 2π these are Theodorsen's). Steady: dC_L/dβ = 2T₁₀ and
//! dC_m,c/4/dβ = −(T₄ + T₁₀)/2, thin-airfoil theory.

/// Theodorsen's T-functions of the hinge position c (|c| < 1); T₉ and T₁₃ also depend on a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TFunctions {
    pub t1: f64,
    pub t3: f64,
    pub t4: f64,
    pub t5: f64,
    pub t7: f64,
    pub t8: f64,
    pub t10: f64,
    pub t11: f64,
    pub t12: f64,
}

impl TFunctions {
    pub fn new(c: f64) -> TFunctions {
        let s = (1.0 - c * c).sqrt();
        let ac = c.acos();
        TFunctions {
            t1: -s * (2.0 + c * c) / 3.0 + c * ac,
            t3: -(0.125 + c * c) * ac * ac + 0.25 * c * s * ac * (7.0 + 2.0 * c * c)
                - 0.125 * (1.0 - c * c) * (5.0 * c * c + 4.0),
            t4: -ac + c * s,
            t5: -(1.0 - c * c) - ac * ac + 2.0 * c * s * ac,
            t7: -(0.125 + c * c) * ac + c * s * (7.0 + 2.0 * c * c) / 8.0,
            t8: -s * (2.0 * c * c + 1.0) / 3.0 + c * ac,
            t10: s + ac,
            t11: ac * (1.0 - 2.0 * c) + s * (2.0 - c),
            t12: s * (2.0 + c) - ac * (2.0 * c + 1.0),
        }
    }
    /// T₉ = ½((1 − c²)^{3/2}/3 + a T₄).
    pub fn t9(&self, c: f64, a: f64) -> f64 {
        0.5 * ((1.0 - c * c).powf(1.5) / 3.0 + a * self.t4)
    }
    /// T₁₃ = ½(−T₇ − (c − a) T₁).
    pub fn t13(&self, c: f64, a: f64) -> f64 {
        0.5 * (-self.t7 - (c - a) * self.t1)
    }
}

/// Theodorsen's hinge moment per unit span (positive in the sense of β, trailing edge down):
/// ```text
/// T_β = −ρb²[(−2T₉ − T₁ + T₄(a − ½)) U b φ̇ + 2T₁₃ b² φ̈ + T₁ b v̈
///            + (T₅ − T₄T₁₀) U² β/π − T₄T₁₁ U b β̇/(2π) − T₃ b² β̈/π]
///       − ρU b² T₁₂ C(k) [U φ − v̇ + b(½ − a) φ̇ + Q_β]
/// ```
/// (NACA Report 496 with h = −v, α = φ.) Coefficients of the non-circulatory part per
/// [φ̇, φ̈, v̈, β, β̇, β̈], and the circulatory factor −ρUb²T₁₂ multiplying C·Q.
pub fn hinge_coefficients(b: f64, a: f64, c: f64, rho: f64, u: f64) -> ([f64; 6], f64) {
    let t = TFunctions::new(c);
    let pi = std::f64::consts::PI;
    let r = -rho * b * b;
    (
        [
            r * (-2.0 * t.t9(c, a) - t.t1 + t.t4 * (a - 0.5)) * u * b,
            r * 2.0 * t.t13(c, a) * b * b,
            r * t.t1 * b,
            r * (t.t5 - t.t4 * t.t10) * u * u / pi,
            -r * t.t4 * t.t11 * u * b / (2.0 * pi),
            -r * t.t3 * b * b / pi,
        ],
        -rho * u * b * b * t.t12,
    )
}

/// Coefficients of the flap loads per unit span, split as in the time-domain plant:
/// non-circulatory lift and moment per (β, β̇, β̈), and the circulatory downwash Q_β per (β, β̇).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlapCoefficients {
    /// Non-circulatory lift per β, β̇, β̈.
    pub lift_nc: [f64; 3],
    /// Non-circulatory moment about the elastic axis per β, β̇, β̈.
    pub moment_nc: [f64; 3],
    /// Q_β per β and β̇ (m/s per rad, m per rad).
    pub downwash: [f64; 2],
}

/// Flap load coefficients for semichord b, elastic axis a, hinge c, density ρ and speed U.
pub fn flap_coefficients(b: f64, a: f64, c: f64, rho: f64, u: f64) -> FlapCoefficients {
    let t = TFunctions::new(c);
    let pi = std::f64::consts::PI;
    let r = rho * b * b;
    FlapCoefficients {
        lift_nc: [0.0, -r * u * t.t4, -r * b * t.t1],
        moment_nc: [
            -r * (t.t4 + t.t10) * u * u,
            -r * (t.t1 - t.t8 - (c - a) * t.t4 + 0.5 * t.t11) * u * b,
            r * (t.t7 + (c - a) * t.t1) * b * b,
        ],
        downwash: [t.t10 * u / pi, b * t.t11 / (2.0 * pi)],
    }
}

/// R. T. Jones' two-lag approximation of Theodorsen's function, C(p̄) ≈ 1/2 + Σ Aᵢ bᵢ/(p̄ + bᵢ),
/// p̄ = p b/U (the Wagner function φ(s) ≈ 1 − 0.165e^{−0.0455s} − 0.335e^{−0.3s}).
pub const JONES_WAGNER: [(f64, f64); 2] = [(0.165, 0.0455), (0.335, 0.3)];
/// Jones-type approximation of the Küssner function, K(p̄) ≈ Σ Aᵢ bᵢ/(p̄ + bᵢ)
/// (ψ(s) ≈ 1 − 0.5e^{−0.13s} − 0.5e^{−s}).
pub const JONES_KUSSNER: [(f64, f64); 2] = [(0.5, 0.13), (0.5, 1.0)];

/// Jones' C at reduced frequency k: 1/2 + Σ Aᵢ bᵢ / (ik + bᵢ).
pub fn jones_theodorsen(k: f64) -> faer::c64 {
    let mut c = faer::c64::new(0.5, 0.0);
    for (a, b) in JONES_WAGNER {
        c += a * b / faer::c64::new(b, k);
    }
    c
}
