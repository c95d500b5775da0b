//! Damping matrices from the model's damping description.

use faer::Mat;

use super::Structure;
use crate::error::{Error, InputError};
use crate::modal;
use crate::model::Damping;

/// Damping as the analyses use it.
#[derive(Debug, Clone)]
pub enum DampingMatrix {
    /// Viscous C (N·s/m and consistent units), valid in time and frequency domain.
    Viscous(Mat<f64>),
    /// Hysteretic: the stiffness becomes (1 + i·g)·K; frequency domain only.
    Hysteretic { g: f64 },
}

impl DampingMatrix {
    /// The viscous C, or a clear error for structural damping in a time-domain analysis.
    pub fn viscous(&self, analysis: &str) -> Result<&Mat<f64>, Error> {
        match self {
            DampingMatrix::Viscous(c) => Ok(c),
            DampingMatrix::Hysteretic { g } => Err(hysteretic_refused(*g, analysis)),
        }
    }
}

/// The error for structural damping in an analysis that needs a viscous C.
pub fn hysteretic_refused(g: f64, analysis: &str) -> Error {
    InputError::new(
        "damping.kind",
        format!("structural damping (g = {g}) is defined in the frequency domain only; {analysis} needs viscous damping"),
    )
    .hint("use kind = \"rayleigh\" or \"modal\" (ζ ≈ g/2 at resonance)")
    .into()
}

/// Builds the damping of a structure:
/// - none: C = 0;
/// - Rayleigh: C = a₀M + a₁K;
/// - modal: C = M Φ diag(2ζᵢωᵢ) Φᵀ M over all wing modes, Φ mass-normalised (the physical form
///   of the paper's eq. 24), so that Φᵀ C Φ = diag(2ζᵢωᵢ);
/// - structural: hysteretic g.
pub fn damping_matrix(s: &Structure, damping: &Damping) -> Result<DampingMatrix, Error> {
    let n = s.len();
    Ok(match damping {
        Damping::None => DampingMatrix::Viscous(Mat::zeros(n, n)),
        Damping::Rayleigh { a0, a1 } => {
            let (m, k) = (s.mass(), s.stiffness());
            DampingMatrix::Viscous(Mat::from_fn(n, n, |i, j| a0 * m[(i, j)] + a1 * k[(i, j)]))
        }
        Damping::Modal(z) => {
            let modes = modal::solve(s, None)?;
            let phi = modes.shapes();
            let mphi = s.mass() * phi;
            let scaled = Mat::from_fn(n, modes.len(), |i, j| {
                mphi[(i, j)] * 2.0 * z.zeta(j) * modes.omega_rad_s[j]
            });
            let c = &scaled * mphi.transpose();
            DampingMatrix::Viscous(Mat::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)])))
        }
        Damping::Structural { g } => DampingMatrix::Hysteretic { g: *g },
    })
}
