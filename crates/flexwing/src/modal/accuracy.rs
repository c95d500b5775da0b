//! What a computed frequency is worth: estimates of its discretization and round-off errors, and
//! the mesh where their sum is smallest.
//!
//! Discretization (relative error of ω, from the element dispersion relations of a uniform run of
//! elements of length h, wavenumber k): Hermite bending with consistent mass overestimates
//! ω by ≈ (kh)⁴/1440 (λ = ω² by (kh)⁴/720), linear torsion with consistent mass by exactly
//! (kh)²/24 (ω_h = ω(1 + (kh)²/24) to leading order). A mode's estimate weighs the two by its
//! kinetic-energy fractions and takes the worst run; k_b = (ω²m/EI)^¼, k_t = ω(j/GJ)^½.
//!
//! Round-off:
//! - through the assembled K (the factorization operator, or a Rayleigh quotient with K): the
//!   worst-case backward error ~ε‖K‖ would perturb ω² by ~ε·λ_max; measured errors grow more
//!   slowly, like ε·(λ_max/ω²)^¾ (fitted below), λ_max ≤ the largest free-element eigenvalue,
//!   720·EI/(m h⁴) in bending and 12·GJ/(j h²) in torsion;
//! - through the statics operator (the dense path and the default Lanczos path): sums over N
//!   elements whose rounding errors add like a random walk, ε·√N, plus the inverse problem's
//!   ε·ω²/ω₁² for the higher modes: ε·(√N + ω²/ω₁²). Measured: ω₁ of the paper wing moves by
//!   5·10⁻¹⁴ between 10³ and 10⁵ elements (ε·√10⁵ = 7·10⁻¹⁴). These paths
//!   report, per mode, whichever of the two Rayleigh quotients has the smaller estimate.
//!
//! The exponent ¾ was fitted on the paper wing (ω₁ by the factorization path against the statics
//! path at 10³–10⁵ elements, `tests/validation/scale.rs`): the estimate is within a factor 5 of
//! the measured error at 10³, 3·10³, 3·10⁴ and 10⁵ elements and 15× above it at 10⁴.

use crate::assembly::Structure;

use super::{Modes, SolverPath};

/// Relative error estimates of one natural frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accuracy {
    /// From the finite-element mesh (positive: FE frequencies are upper bounds).
    pub discretization: f64,
    /// From floating-point round-off on the solver's path.
    pub roundoff: f64,
}

impl Accuracy {
    pub fn total(&self) -> f64 {
        self.discretization + self.roundoff
    }
}

/// Largest eigenvalue (rad²/s²) of any free element of the mesh: an upper bound of K φ = λ M φ's.
pub fn lambda_max_bound(s: &Structure) -> f64 {
    s.runs
        .iter()
        .map(|r| {
            let h = r.element_length_m;
            (720.0 * r.ei / (r.m * h.powi(4))).max(12.0 * r.gj / (r.j * h * h))
        })
        .fold(0.0, f64::max)
}

pub(super) fn estimate(s: &Structure, modes: &Modes) -> Vec<Accuracy> {
    let lmax = lambda_max_bound(s);
    let elements: usize = s.runs.iter().map(|r| r.elements).sum();
    (0..modes.len())
        .map(|i| {
            let w = modes.omega_rad_s[i];
            let (fb, ft) = (modes.bending_fraction[i], modes.torsion_fraction[i]);
            let disc = s
                .runs
                .iter()
                .map(|r| {
                    let h = r.element_length_m;
                    let kb = (w * w * r.m / r.ei).powf(0.25);
                    let kt = w * (r.j / r.gj).sqrt();
                    fb * (kb * h).powi(4) / 1440.0 + ft * (kt * h).powi(2) / 24.0
                })
                .fold(0.0, f64::max);
            // The inverse operator's lowest eigenvalue: ω₁², or the lowest wing mode's where
            // soft root springs were deflated (their rigid-like modes are not in its operator).
            let l1 = modes.reference_omega2;
            let through_k = f64::EPSILON * (lmax / (w * w)).powf(0.75);
            let through_f = f64::EPSILON * ((elements as f64).sqrt() + w * w / l1);
            let roundoff = match modes.solver {
                SolverPath::Lanczos(super::InverseOperator::Factorization) => through_k,
                _ => through_k.min(through_f),
            };
            let inv = modes.inverse_residuals[i];
            Accuracy {
                discretization: disc,
                roundoff: if inv.is_nan() {
                    roundoff
                } else {
                    roundoff.max(inv)
                },
            }
        })
        .collect()
}

/// Round-off below this relative size is not worth a warning: no engineering use of a natural
/// frequency needs ten digits.
pub const WARN_ABOVE: f64 = 1e-9;

/// The element count (all runs refined alike) where the estimated total error of mode 1 is
/// smallest: discretization ∝ N^-p (p = 4 bending, 2 torsion), round-off ∝ N^q (q = 4 through the
/// assembled K, ½ through statics), so the sum is least at N* = N·(p·disc / (q·round))^(1/(p+q)).
pub fn best_element_count(s: &Structure, modes: &Modes) -> Option<f64> {
    let a = modes.accuracy.first()?;
    let elements: usize = s.runs.iter().map(|r| r.elements).sum();
    let p = if modes.bending_fraction[0] >= 0.5 {
        4.0
    } else {
        2.0
    };
    let q = match modes.solver {
        SolverPath::Lanczos(super::InverseOperator::Factorization) => 4.0,
        _ => 0.5,
    };
    Some(elements as f64 * (p * a.discretization / (q * a.roundoff)).powf(1.0 / (p + q)))
}

/// A warning when round-off outweighs the discretization error of the lowest mode and exceeds
/// [`WARN_ABOVE`], naming the element count where accuracy is best.
pub fn roundoff_warning(s: &Structure, modes: &Modes) -> Option<String> {
    let a = modes.accuracy.first()?;
    if a.roundoff <= a.discretization || a.roundoff <= WARN_ABOVE {
        return None;
    }
    let elements: usize = s.runs.iter().map(|r| r.elements).sum();
    let best = best_element_count(s, modes)?;
    let factored = matches!(
        modes.solver,
        SolverPath::Lanczos(super::InverseOperator::Factorization)
    );
    Some(format!(
        "round-off (≈{:.1e}) exceeds the discretization error (≈{:.1e}) of mode 1 at {elements} elements; \
         accuracy is best near {best:.0} elements{}",
        a.roundoff,
        a.discretization,
        if factored {
            " (the statics operator (`inverse`) avoids this round-off)"
        } else {
            ""
        }
    ))
}
