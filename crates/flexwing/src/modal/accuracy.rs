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

use super::{MAX_BACKWARD_ERROR, MAX_BACKWARD_ERROR_DENSE, Modes, SolverPath};
use crate::error::Error;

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

/// The dense path's highest modes are warned for, rather than refused, up to this multiple of
/// their own round-off scale ε·λ/λ_ref (the flexibility reduction's accuracy for a mode of
/// eigenvalue λ): beyond it the shape is wrong, not merely imprecise.
const HIGH_MODE_ROUNDOFF_FACTOR: f64 = 1e4;

/// Every pair either path returns is checked in the original pencil: a backward error
/// ‖Kφ − ω²Mφ‖/(‖K‖‖φ‖) above [`MAX_BACKWARD_ERROR`] (Lanczos) or [`MAX_BACKWARD_ERROR_DENSE`]
/// means the solve went wrong, not round-off: a failed analysis naming the mode, its residual
/// and a remedy, never a mode table. Exception, warned instead: the dense path's highest modes,
/// above √(λ_ref·λ_max) where `finish` takes the K Rayleigh quotient, whose shapes the
/// flexibility reduction gets only to ε·λ/λ_ref (measured up to 3e-8 on 180-DoF complete
/// solves); their ω is the Rayleigh quotient's, second order in the shape error.
pub(super) fn check_residuals(
    s: &Structure,
    modes: &mut Modes,
    path: SolverPath,
) -> Result<(), Error> {
    let (max, high) = match path {
        SolverPath::Dense => (
            MAX_BACKWARD_ERROR_DENSE,
            (modes.reference_omega2 * lambda_max_bound(s)).sqrt(),
        ),
        SolverPath::Lanczos(_) => (MAX_BACKWARD_ERROR, f64::INFINITY),
    };
    let bad = |r: f64| r.is_nan() || r > max; // NaN fails too: not `r > max`
    let is_high = |i: usize| modes.omega_rad_s[i].powi(2) > high;
    // The exception is bounded by each mode's own round-off scale ε·λ/λ_ref: a highest mode's
    // shape off by more than HIGH_MODE_ROUNDOFF_FACTOR times it is wrong, an error like any
    // other.
    let lambda_ref = modes.reference_omega2.max(f64::MIN_POSITIVE);
    let high_bad: Vec<usize> = (0..modes.len())
        .filter(|&i| {
            let r = modes.residuals[i];
            let scale = f64::EPSILON * modes.omega_rad_s[i].powi(2) / lambda_ref;
            is_high(i) && bad(r) && r <= HIGH_MODE_ROUNDOFF_FACTOR * scale
        })
        .collect();
    if let (Some(&first), Some(worst)) = (
        high_bad.first(),
        high_bad
            .iter()
            .map(|&i| modes.residuals[i])
            .reduce(f64::max),
    ) {
        modes.warnings.push(format!(
            "{} of the highest modes (from mode {}, {:.4e} rad/s) have shape residuals up to \
             {worst:.1e} > {max:.0e}: the dense reduction resolves their shapes only to \
             ε·λ/λ₁ (their frequencies are Rayleigh quotients); use fewer modes or a coarser mesh \
             where the shapes matter",
            high_bad.len(),
            first + 1,
            modes.omega_rad_s[first]
        ));
    }
    let Some((i, r)) = (0..modes.len())
        .map(|i| (i, modes.residuals[i]))
        .find(|&(i, r)| bad(r) && !high_bad.contains(&i))
    else {
        return Ok(());
    };
    Err(Error::non_finite(
        "modal analysis",
        format!(
            "mode {} ({:.6e} rad/s) by the {} solver: residual ‖Kφ − ω²Mφ‖/(‖K‖‖φ‖) = {r:.1e} > \
             {max:.0e}, the solver's accuracy (hint: a very soft or very stiff \
             root spring or property contrast: try the other solver (`--solver dense` below \
             20000 DoFs), or springs closer to the wing's stiffness)",
            i + 1,
            modes.omega_rad_s[i],
            match path {
                SolverPath::Dense => "dense",
                SolverPath::Lanczos(_) => "Lanczos",
            }
        ),
    ))
}
