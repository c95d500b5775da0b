//! Strip theory on the beam: per unit span, with v positive up, φ positive nose-up, b the
//! semichord, a the elastic axis in semichords aft of mid-chord and a₀ the lift slope (2π for
//! thin-airfoil theory), Theodorsen's lift L (up) and moment M (nose-up, about the elastic axis)
//! for harmonic motion at ω (k = ωb/U) are f = −A(iω) [v; φ] with
//!
//! ```text
//! A = −ω² M_a + iω C_a + K_a
//! M_a = ρπ [ b²,  b³a ; b³a, b⁴(1/8 + a²) ]
//! C_a = ρU [ a₀bC,  −(πb² + a₀b²C(½ − a)) ; a₀b²(a + ½)C,  πb³(½ − a) − a₀b³(a + ½)(½ − a)C ]
//! K_a = ρU² [ 0, −a₀bC ; 0, −a₀b²(a + ½)C ]
//! ```
//! (Bisplinghoff, Ashley & Halfman, Aeroelasticity, §5-6, with h = −v; a₀ replaces 2π in the
//! circulatory terms.) Each element integrates A consistently with its shape functions:
//! ∫ N_aᵀ A_ab N_b dx, N_v Hermite and N_φ linear, i.e. the same integrals as the consistent
//! mass matrix.

use faer::{Mat, MatRef, c64};

use super::theodorsen::{Theory, theodorsen_with_slope};
use crate::assembly::Structure;
use crate::element::{self, Mat6};
use crate::model::{Model, StripAero};

/// The four DoF-pair blocks of the strip integrals.
const BLOCKS: usize = 4; // vv, vφ, φv, φφ

/// Projected strip integrals of one aerodynamic segment: P_ab = Tᵀ (Σ_e ∫ N_aᵀ N_b dx) T for the
/// basis T (modes, or identity for physical coordinates).
pub struct SegmentPatterns {
    pub aero: StripAero,
    /// Index of the segment in the model.
    pub segment: usize,
    patterns: [Mat<f64>; BLOCKS],
}

/// The strip-integral blocks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Block {
    /// ∫ N_vᵀ N_v dx
    VV = 0,
    /// ∫ N_vᵀ N_φ dx
    VPhi = 1,
    /// ∫ N_φᵀ N_v dx
    PhiV = 2,
    /// ∫ N_φᵀ N_φ dx
    PhiPhi = 3,
}

impl SegmentPatterns {
    pub fn pattern(&self, b: Block) -> &Mat<f64> {
        &self.patterns[b as usize]
    }
}

/// The aerodynamic operator of a wing in a basis, ready to be evaluated at (ρ, U, ω).
pub struct AeroModel {
    pub segments: Vec<SegmentPatterns>,
    /// Reference semichord for the reduced frequency k = ω b_ref / U (m): the first aerodynamic
    /// segment's.
    pub b_ref_m: f64,
    pub theory: Theory,
}

impl AeroModel {
    /// Builds the projected strip integrals in the basis `t` (n × r).
    ///
    /// Element by element, P_ab = Σ_e T_eᵀ g_ab,e T_e with T_e the 6 rows of T at the element's
    /// equations: O(elements·(36 r + 6 r²)) operations and O(r²) memory, where forming the global
    /// n × n integrals G_ab and then Tᵀ G_ab T densely was 4 n² memory per segment and O(n² r)
    /// operations (3.7 GB at 2000 elements for the divergence solver's identity basis). Only the
    /// columns of T_e that are not all zero enter the update, so a sparse basis (the identity) costs
    /// O(36) per element instead of O(6 r²). Summation order differs from the dense product: the
    /// patterns agree with it to round-off (tests/validation/divergence.rs).
    pub fn new(
        model: &Model,
        s: &Structure,
        t: MatRef<'_, f64>,
        theory: Theory,
    ) -> Option<AeroModel> {
        let r = t.ncols();
        let mut segments = Vec::new();
        // Scratch per element: the active columns of T_e, T_e over them, and g T_e.
        let mut cols: Vec<usize> = Vec::with_capacity(r);
        let mut te: Vec<[f64; 6]> = Vec::with_capacity(r);
        let mut gte: Vec<[f64; 6]> = Vec::with_capacity(r);
        for (si, seg) in model.segments.iter().enumerate() {
            let Some(aero) = seg.aero else { continue };
            let mut patterns: [Mat<f64>; BLOCKS] = std::array::from_fn(|_| Mat::zeros(r, r));
            for (e, el) in model
                .elements
                .iter()
                .enumerate()
                .filter(|(_, el)| el.segment == si)
            {
                let g = element_blocks(el.length_m);
                let eqs = element_eqs(s, e);
                cols.clear();
                te.clear();
                for c in 0..r {
                    let mut row = [0.0; 6];
                    for (i, eq) in eqs.iter().enumerate() {
                        if let Some(q) = eq {
                            row[i] = t[(*q, c)];
                        }
                    }
                    if row.iter().any(|&x| x != 0.0) {
                        cols.push(c);
                        te.push(row);
                    }
                }
                for (blk, gb) in g.iter().enumerate() {
                    // (g T_e) column by column, then P[ci, cj] += T_e[:, ci] · (g T_e)[:, cj].
                    gte.clear();
                    gte.extend(te.iter().map(|x| {
                        std::array::from_fn(|i| (0..6).map(|k| gb[i][k] * x[k]).sum::<f64>())
                    }));
                    let p = &mut patterns[blk];
                    for (&cj, y) in cols.iter().zip(&gte) {
                        for (&ci, x) in cols.iter().zip(&te) {
                            p[(ci, cj)] += (0..6).map(|k| x[k] * y[k]).sum::<f64>();
                        }
                    }
                }
            }
            segments.push(SegmentPatterns {
                aero,
                segment: si,
                patterns,
            });
        }
        let b_ref_m = segments.first()?.aero.semichord_m();
        Some(AeroModel {
            segments,
            b_ref_m,
            theory,
        })
    }

    pub fn dim(&self) -> usize {
        self.segments[0].patterns[0].nrows()
    }

    /// A(iω) = −ω²M_a + iωC_a + K_a in the basis, at density ρ (kg/m³), speed U (m/s), ω (rad/s).
    pub fn evaluate(&self, rho: f64, u: f64, omega: f64) -> Mat<c64> {
        let r = self.dim();
        let mut out = Mat::<c64>::zeros(r, r);
        for seg in &self.segments {
            let coef = strip_coefficients(&seg.aero, rho, u, omega, self.theory);
            for (blk, c) in coef.iter().enumerate() {
                let p = &seg.patterns[blk];
                for j in 0..r {
                    for i in 0..r {
                        out[(i, j)] += *c * p[(i, j)];
                    }
                }
            }
        }
        out
    }

    /// [`Self::evaluate`] and dA/dω at fixed ρ and U (see [`strip_coefficients_with_slope`]).
    pub fn evaluate_with_slope(&self, rho: f64, u: f64, omega: f64) -> (Mat<c64>, Mat<c64>) {
        let r = self.dim();
        let mut out = Mat::<c64>::zeros(r, r);
        let mut slope = Mat::<c64>::zeros(r, r);
        for seg in &self.segments {
            let (coef, dcoef) =
                strip_coefficients_with_slope(&seg.aero, rho, u, omega, self.theory);
            for blk in 0..BLOCKS {
                let p = &seg.patterns[blk];
                let (c, dc) = (coef[blk], dcoef[blk]);
                for j in 0..r {
                    for i in 0..r {
                        out[(i, j)] += c * p[(i, j)];
                        slope[(i, j)] += dc * p[(i, j)];
                    }
                }
            }
        }
        (out, slope)
    }

    /// ω-independent part per ρU² at k = 0 (C = 1): the static aerodynamic stiffness K̂.
    pub fn static_stiffness_per_rho_u2(&self) -> Mat<f64> {
        let a = self.evaluate(1.0, 1.0, 0.0);
        Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)].re)
    }
}

/// Strip theory is the first theory behind the seam. It is incompressible: built for any Mach
/// number, it reports 0 (the analysis layer warns when the flight condition's Mach is above 0).
impl super::operator::AeroOperator for AeroModel {
    fn theory_name(&self) -> String {
        format!("strip/{}", self.theory.name())
    }
    fn dim(&self) -> usize {
        AeroModel::dim(self)
    }
    fn b_ref_m(&self) -> f64 {
        self.b_ref_m
    }
    fn mach(&self) -> f64 {
        0.0
    }
    fn evaluate(&self, rho_kg_m3: f64, speed_m_s: f64, omega_rad_s: f64) -> Mat<c64> {
        AeroModel::evaluate(self, rho_kg_m3, speed_m_s, omega_rad_s)
    }
    fn try_evaluate_with_slope(
        &self,
        rho_kg_m3: f64,
        speed_m_s: f64,
        omega_rad_s: f64,
    ) -> Result<(Mat<c64>, Mat<c64>), crate::error::Error> {
        Ok(self.evaluate_with_slope(rho_kg_m3, speed_m_s, omega_rad_s))
    }
    fn static_stiffness_per_rho_u2(&self) -> Mat<f64> {
        AeroModel::static_stiffness_per_rho_u2(self)
    }
}

/// Equation numbers of the 6 DoFs of element `e` (nodes e and e + 1), `None` where the support
/// eliminates one.
pub(crate) fn element_eqs(s: &Structure, e: usize) -> [Option<usize>; 6] {
    std::array::from_fn(|i| s.dofs.eq(e + i / 3, crate::assembly::Dof::ALL[i % 3]))
}

/// The four strip-integral blocks of one element of length `l` in the local DoF order
/// [v₁, θ₁, φ₁, v₂, θ₂, φ₂], as [vv, vφ, φv, φφ] ([`Block`] order): ∫N_vᵀN_v dx is the consistent
/// mass kernel with m = 1, ∫N_φᵀN_φ dx the one with j = 1, and ∫N_vᵀN_φ dx the static-unbalance
/// kernel with s = −1 (its v rows for vφ, its φ rows for φv). θ belongs to the Hermite "v" field.
pub(crate) fn element_blocks(l: f64) -> [Mat6; BLOCKS] {
    let vv = element::mass(l, 1.0, 0.0, 0.0);
    let pp = element::mass(l, 0.0, 1.0, 0.0);
    let cross = element::mass(l, 0.0, 0.0, -1.0);
    const IS_V: [bool; 6] = [true, true, false, true, true, false];
    let mut vphi = [[0.0; 6]; 6];
    let mut phiv = [[0.0; 6]; 6];
    for r in 0..6 {
        for c in 0..6 {
            if IS_V[r] && !IS_V[c] {
                vphi[r][c] = cross[r][c];
            }
            if !IS_V[r] && IS_V[c] {
                phiv[r][c] = cross[r][c];
            }
        }
    }
    [vv, vphi, phiv, pp]
}

/// The 2×2 strip operator A(iω) per unit span as [vv, vφ, φv, φφ].
pub fn strip_coefficients(s: &StripAero, rho: f64, u: f64, omega: f64, theory: Theory) -> [c64; 4] {
    strip_coefficients_with_slope(s, rho, u, omega, theory).0
}

/// [`strip_coefficients`] and their derivatives with respect to ω at fixed ρ and U. With
/// A = ρ(−ω²M_a + iωU C_a(C) + U²K_a(C)), C_a and K_a affine in C = C(k), k = ωb/U:
///
/// ```text
/// dA/dω = ρ(−2ωM_a + iU C_a + iωU ∂C_a/∂C · C′ + U² ∂K_a/∂C · C′),   C′ = dC/dk · b/U
/// ```
///
/// (dC/dk in closed form, [`super::theodorsen::theodorsen_with_slope`]; C′ = 0 for the
/// quasi-steady and steady theories and at U = 0, where C is the constant 1/2).
pub fn strip_coefficients_with_slope(
    s: &StripAero,
    rho: f64,
    u: f64,
    omega: f64,
    theory: Theory,
) -> ([c64; 4], [c64; 4]) {
    let (b, a, a0) = (s.semichord_m(), s.a(), s.lift_slope);
    let pi = std::f64::consts::PI;
    let k = if u > 0.0 {
        omega * b / u
    } else {
        f64::INFINITY
    };
    let zero = c64::new(0.0, 0.0);
    let (c, dc_domega) = match theory {
        Theory::Unsteady if k.is_finite() => {
            let (c, dc_dk) = theodorsen_with_slope(k);
            (c, dc_dk * (b / u))
        }
        Theory::Unsteady => (c64::new(0.5, 0.0), zero),
        _ => (c64::new(1.0, 0.0), zero),
    };
    let iw = c64::new(0.0, omega);
    let w2 = omega * omega;
    let (ma, apparent) = match theory {
        Theory::Steady => ([0.0; 4], 0.0),
        _ => (
            [
                pi * b * b,
                pi * b.powi(3) * a,
                pi * b.powi(3) * a,
                pi * b.powi(4) * (0.125 + a * a),
            ],
            1.0,
        ),
    };
    let rate = if theory == Theory::Steady { 0.0 } else { 1.0 };
    // The circulatory parts of C_a and K_a, proportional to C (here for a given C).
    let circulatory = |c: c64| -> ([c64; 4], [c64; 4]) {
        (
            [
                c * (a0 * b) * rate,
                -(c * (a0 * b * b * (0.5 - a))) * rate,
                c * (a0 * b * b * (a + 0.5)) * rate,
                -(c * (a0 * b.powi(3) * (a + 0.5) * (0.5 - a))) * rate,
            ],
            [zero, -c * (a0 * b), zero, -c * (a0 * b * b * (a + 0.5))],
        )
    };
    // The apparent-mass (non-circulatory) damping of C_a, independent of C.
    let apparent_ca = [
        0.0,
        -apparent * pi * b * b * rate,
        0.0,
        apparent * pi * b.powi(3) * (0.5 - a) * rate,
    ];
    let (cc, ka) = circulatory(c);
    let ca: [c64; 4] = std::array::from_fn(|i| cc[i] + apparent_ca[i]);
    let (dca, dka) = circulatory(dc_domega);
    let value = std::array::from_fn(|i| {
        rho * (c64::new(-w2 * ma[i], 0.0) + iw * ca[i] * u + ka[i] * (u * u))
    });
    let slope = std::array::from_fn(|i| {
        rho * (c64::new(-2.0 * omega * ma[i], 0.0)
            + c64::new(0.0, u) * ca[i]
            + iw * dca[i] * u
            + dka[i] * (u * u))
    });
    (value, slope)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// dA/dω of every theory against a central difference of A (step 1e-6 ω: truncation
    /// ~1e-12 ω²|A‴|, round-off ~1e-10 of |A|/ω), at reduced frequencies 0.01 to 3 and at U = 0.
    #[test]
    fn slope_matches_central_difference() {
        let s = StripAero {
            chord_m: 1.8288,
            elastic_axis: 0.33,
            lift_slope: 2.0 * std::f64::consts::PI,
        };
        for theory in [Theory::Unsteady, Theory::QuasiSteady, Theory::Steady] {
            for (u, omega) in [(100.0, 1.1), (100.0, 50.0), (30.0, 98.0), (0.0, 40.0)] {
                let h = 1e-6 * omega;
                let (_, slope) = strip_coefficients_with_slope(&s, 1.225, u, omega, theory);
                let hi = strip_coefficients(&s, 1.225, u, omega + h, theory);
                let lo = strip_coefficients(&s, 1.225, u, omega - h, theory);
                let scale = strip_coefficients(&s, 1.225, u, omega, theory)
                    .iter()
                    .fold(0.0_f64, |m, c| m.max(c.norm()))
                    / omega
                    + 1e-300;
                for i in 0..4 {
                    let fd = (hi[i] - lo[i]) / (2.0 * h);
                    let err = (fd - slope[i]).norm() / scale;
                    assert!(
                        err < 1e-7,
                        "{theory:?} U {u} ω {omega} [{i}]: {} vs {fd}",
                        slope[i]
                    );
                }
            }
        }
    }
}
