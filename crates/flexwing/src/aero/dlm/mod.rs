//! Doublet-lattice method (DLM): the box-level aerodynamic influence coefficients Q_jj of a
//! planar lifting surface in subsonic harmonic motion (issue 13 item 1). Pure aerodynamics: the
//! boxes come from the caller.
//!
//! # Conventions (docs/aeroelastic.md, "Doublet-lattice method")
//!
//! * Axes: x aft (the free stream U is along +x), y outboard, z up; the surface is z = 0.
//! * Time dependence e^{iωt}; `k_per_m` = ω/U in 1/m (PanelAero's k; flexwing's reduced
//!   frequency k_b = ω b_ref/U is `k_per_m · b_ref`). The kernel's downstream phase lag is
//!   e^{−iω x₀/U}.
//! * w_j: the normalwash at collocation point j, the +z component of the onset flow relative to
//!   the surface, so a plate at angle of attack α (nose up) has w/U = +α; a surface heaving
//!   with velocity ḣ (up) has w = −ḣ. In harmonic motion of the surface z = h(x, y) e^{iωt}:
//!   w/U = −(∂h/∂x + i (ω/U) h).
//! * Δc_p,j = (p_lower − p_upper)/q∞ on box j, positive lifting (+z).
//! * Δc_p = Q w/U, Q = −A⁻¹, A the normalwash of unit Δc_p: exactly PanelAero's
//!   `Qjj = -inv(Ajj)` (DLR PanelAero, Voß 2020–2025) including its sign, so no mapping is
//!   needed. The lift of box j is Δc_p,j q∞ S_j at its load point (1/4 chord, mid-span).
//! * `Symmetry::Wall` mirrors every box in y = 0 with the same normalwash (symmetric motion
//!   of a full wing), `Symmetry::Free` has no image. `Wall` equals PanelAero on the explicitly
//!   mirrored grid (Q_RR + Q_RL); PanelAero's own `xz_symmetry` agrees at k = 0 only (its
//!   mirrored boxes keep T₁ = +1 in the doublet-lattice increment, docs/aeroelastic.md).
//!
//! # Method
//!
//! A = A_VLM + A_DLM. The steady part A_VLM is a vortex lattice: a horseshoe on each box's
//! 1/4-chord line with trailing legs to +∞, normalwash at the 3/4-chord mid-span point, by
//! Biot–Savart in Prandtl–Glauert coordinates (x/β, y, z), β = √(1−M²); a box of mean chord c
//! and load Δc_p has circulation Γ = Δc_p U c/2. The oscillatory increment A_DLM is the
//! doublet lattice with the steady kernel subtracted (Albano & Rodden 1969 AIAA J. 7(2)
//! 279–285; Rodden, Giesing & Kálmán 1971 AGARD CP-80; Rodden, Taylor & McIntosh 1998 J.
//! Aircraft 35(5) 720–727; Blair 1992 WL-TR-92-3028), so k = 0 gives the vortex lattice
//! exactly. The kernel numerator is fitted across the box span by a parabola (Albano–Rodden,
//! three points, with Laschka's 11-term exponential approximation of the kernel integral) or
//! a quartic (Rodden–Taylor–McIntosh, five points, with Desmarais' 12-term approximation) —
//! the same pairings as PanelAero's `parabolic` and `quartic` methods (Kotikalpudi/PanelAero
//! documentation), which this module reproduces to round-off.
//!
//! Assembly is one rayon task per receiving box row; the kernel is straight-line scalar code
//! over arrays of senders. Q = −A⁻¹ by one complex partial-pivoting LU (faer).

mod kernel;
pub mod operator;
pub mod spline;
pub mod surface;
pub use operator::{DlmOperator, DlmTable, TableReport};
pub use spline::Spline;
pub use surface::{BoxInfo, Surface};

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, c64};
use rayon::prelude::*;

use crate::Error;

/// A planar (z = 0), trapezoidal box: corners (x, y) in m, in the order inboard leading edge,
/// outboard leading edge, outboard trailing edge, inboard trailing edge; x aft, y outboard
/// (y ≥ 0). The side edges are streamwise (inboard corners share y, outboard corners share y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DlmBox {
    pub corners: [[f64; 2]; 4],
}

fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

impl DlmBox {
    /// Area of the trapezoid (shoelace formula).
    pub fn area(&self) -> f64 {
        let c = &self.corners;
        0.5 * (0..4)
            .map(|i| {
                let (p, q) = (c[i], c[(i + 1) % 4]);
                p[0] * q[1] - q[0] * p[1]
            })
            .sum::<f64>()
            .abs()
    }

    /// The 1/4-chord line's end points (inboard, outboard): the bound vortex and the doublet line.
    pub fn quarter_chord_points(&self) -> ([f64; 2], [f64; 2]) {
        let c = &self.corners;
        (lerp(c[0], c[3], 0.25), lerp(c[1], c[2], 0.25))
    }

    /// The 1/4-chord mid-span point, where the box's lift acts.
    pub fn load_point(&self) -> [f64; 2] {
        let (a, b) = self.quarter_chord_points();
        lerp(a, b, 0.5)
    }

    /// The 3/4-chord mid-span point, where the normalwash is imposed (the Pistolesi point of
    /// a 2-D flat plate: a vortex at 1/4 chord with collocation at 3/4 chord gives 2π).
    pub fn collocation_point(&self) -> [f64; 2] {
        let c = &self.corners;
        lerp(lerp(c[0], c[1], 0.5), lerp(c[3], c[2], 0.5), 0.75)
    }

    /// Span (y extent) of the box.
    fn width(&self) -> f64 {
        self.corners[1][1] - self.corners[0][1]
    }
}

/// Image convention for the plane y = 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Symmetry {
    /// Mirror image in y = 0 with the same sign of the normalwash: the symmetric motion of a
    /// full wing (a wind-tunnel wall at the root).
    Wall,
    /// No image: the boxes are the whole surface.
    Free,
}

/// Spanwise approximation of the kernel numerator across a box's doublet line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Numerator {
    /// Rodden, Taylor & McIntosh 1998: quartic through five points, Desmarais' integrals (default).
    #[default]
    Quartic,
    /// Albano & Rodden 1969: parabola through three points, Laschka's integrals.
    Parabolic,
}

/// One influencing doublet/vortex line (a box or its image), oriented with y increasing.
#[derive(Clone, Copy)]
struct Sender {
    /// 1/4-chord end points, the first at smaller y.
    p1: [f64; 2],
    p3: [f64; 2],
    /// Mid-point of the 1/4-chord line (the sending point).
    s: [f64; 2],
    /// Semi-width e and tan Λ of the 1/4-chord line.
    e: f64,
    tan_sweep: f64,
    /// Mean chord area/width (the chord of the box at mid-span).
    chord: f64,
}

impl Sender {
    fn new(p1: [f64; 2], p3: [f64; 2], chord: f64) -> Self {
        let e = 0.5 * (p3[1] - p1[1]);
        Self {
            p1,
            p3,
            s: lerp(p1, p3, 0.5),
            e,
            tan_sweep: (p3[0] - p1[0]) / (2.0 * e),
            chord,
        }
    }
}

fn check_boxes(boxes: &[DlmBox], symmetry: Symmetry) -> Result<(), Error> {
    if boxes.is_empty() {
        return Err(Error::input("dlm.boxes", "no boxes"));
    }
    for (j, b) in boxes.iter().enumerate() {
        let field = || format!("dlm.boxes[{j}]");
        let c = &b.corners;
        if c.iter().flatten().any(|v| !v.is_finite()) {
            return Err(Error::input(field(), format!("non-finite corner in {c:?}")));
        }
        let w = b.width();
        let (ci, co) = (c[3][0] - c[0][0], c[2][0] - c[1][0]);
        let scale = w.abs().max(ci.abs()).max(co.abs());
        if w <= 0.0 || ci <= 0.0 || co <= 0.0 {
            return Err(Error::input(
                field(),
                format!(
                    "degenerate or misordered box {c:?}: need outboard y > inboard y and trailing x > leading x on both sides (corners: inboard LE, outboard LE, outboard TE, inboard TE)"
                ),
            ));
        }
        if (c[3][1] - c[0][1]).abs() > 1e-9 * scale || (c[2][1] - c[1][1]).abs() > 1e-9 * scale {
            return Err(Error::input(
                field(),
                format!("box {c:?}: side edges must be streamwise (equal y at LE and TE)"),
            ));
        }
        if symmetry == Symmetry::Wall && c.iter().any(|p| p[1] < 0.0) {
            return Err(Error::input(
                field(),
                format!("box {c:?} has y < 0 with Symmetry::Wall (the image plane is y = 0)"),
            ));
        }
    }
    Ok(())
}

/// Q_jj: Δc_p,j = Σ_k Q_jk (w_k/U), w the normalwash at the collocation points (positive up,
/// +z), at Mach `mach` and frequency `k_per_m` = ω/U (1/m, PanelAero's convention; flexwing's
/// k = ω b_ref/U is converted by the caller). k = 0 gives the steady vortex-lattice AIC.
/// Conventions and sources: the module documentation.
///
/// Errors: M ∉ [0, 1), k < 0 or non-finite, no boxes, a degenerate, misordered, non-streamwise
/// or (with `Wall`) y < 0 box, a collocation point on the spanwise extension of another box's
/// side edge (where the planar kernel integral is singular), and a singular A.
pub fn aic(
    boxes: &[DlmBox],
    mach: f64,
    k_per_m: f64,
    symmetry: Symmetry,
    numerator: Numerator,
) -> Result<Mat<c64>, Error> {
    if !(mach.is_finite() && (0.0..1.0).contains(&mach)) {
        return Err(Error::input(
            "dlm.mach",
            format!("Mach {mach} outside [0, 1): the doublet lattice here is subsonic"),
        ));
    }
    if !(k_per_m.is_finite() && k_per_m >= 0.0) {
        return Err(Error::input(
            "dlm.k",
            format!("reduced frequency ω/U = {k_per_m} 1/m must be finite and ≥ 0"),
        ));
    }
    check_boxes(boxes, symmetry)?;
    let n = boxes.len();
    let mut senders: Vec<Sender> = boxes
        .iter()
        .map(|b| {
            let (p1, p3) = b.quarter_chord_points();
            Sender::new(p1, p3, b.area() / b.width())
        })
        .collect();
    if symmetry == Symmetry::Wall {
        // The image of box s: the same line reflected, re-oriented so that y increases
        // (outboard end first); same chord, same strength (symmetric normalwash).
        for s in 0..n {
            let (p1, p3) = (senders[s].p1, senders[s].p3);
            let img = Sender::new([p3[0], -p3[1]], [p1[0], -p1[1]], senders[s].chord);
            senders.push(img);
        }
    }
    let receivers: Vec<[f64; 2]> = boxes.iter().map(DlmBox::collocation_point).collect();
    // The singular case of the planar kernel integral (F, L unbounded at ȳ = ±e).
    for (j, r) in receivers.iter().enumerate() {
        for (s, snd) in senders.iter().enumerate() {
            let ybar = r[1] - snd.s[1];
            if ((ybar.abs() - snd.e) / snd.e).abs() < 1e-9 {
                return Err(Error::input(
                    format!("dlm.boxes[{j}]"),
                    format!(
                        "collocation point y = {} lies on a side edge line of box {} (y = {}): align the spanwise box divisions",
                        r[1],
                        s % n,
                        snd.s[1] + ybar.signum() * snd.e
                    ),
                ));
            }
        }
    }
    let beta = (1.0 - mach * mach).sqrt();
    let stretch = |p: [f64; 2]| [p[0] / beta, p[1]];
    let unsteady = k_per_m > 0.0;
    let rows: Vec<Vec<c64>> = receivers
        .par_iter()
        .map(|&r| {
            let mut row = vec![c64::new(0.0, 0.0); n];
            let rs = stretch(r);
            for (s, snd) in senders.iter().enumerate() {
                // Steady: Biot–Savart of the horseshoe in Prandtl–Glauert coordinates,
                // w/U per unit Δc_p = D c/2 (Γ = Δc_p U c/2).
                let tiny = 1e-12 * snd.e;
                let d = kernel::horseshoe_w(rs, stretch(snd.p1), stretch(snd.p3), tiny);
                let mut a = c64::new(0.5 * snd.chord * d, 0.0);
                if unsteady {
                    a += kernel::normalwash_increment(
                        r[0] - snd.s[0],
                        r[1] - snd.s[1],
                        snd.e,
                        snd.tan_sweep,
                        snd.chord,
                        k_per_m,
                        mach,
                        numerator,
                    );
                }
                row[s % n] += a;
            }
            row
        })
        .collect();
    if rows
        .iter()
        .flatten()
        .any(|v| !v.re.is_finite() || !v.im.is_finite())
    {
        return Err(Error::non_finite(
            "dlm.aic",
            "non-finite influence coefficient (box geometry)",
        ));
    }
    let a = Mat::from_fn(n, n, |i, j| rows[i][j]);
    let q = a.partial_piv_lu().inverse();
    for j in 0..n {
        for i in 0..n {
            let v = q[(i, j)];
            if !v.re.is_finite() || !v.im.is_finite() {
                return Err(Error::Singular {
                    stage: "dlm.aic".into(),
                    detail: "the normalwash matrix A is singular (overlapping boxes?)".into(),
                });
            }
        }
    }
    Ok(Mat::from_fn(n, n, |i, j| -q[(i, j)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(span: f64, chord: f64, nx: usize, ny: usize) -> Vec<DlmBox> {
        let mut v = Vec::new();
        for iy in 0..ny {
            for ix in 0..nx {
                let (y0, y1) = (
                    span * iy as f64 / ny as f64,
                    span * (iy + 1) as f64 / ny as f64,
                );
                let (x0, x1) = (
                    chord * ix as f64 / nx as f64,
                    chord * (ix + 1) as f64 / nx as f64,
                );
                v.push(DlmBox {
                    corners: [[x0, y0], [x0, y1], [x1, y1], [x1, y0]],
                });
            }
        }
        v
    }

    #[test]
    fn bad_input_is_an_error() {
        let b = rect(1.0, 1.0, 2, 2);
        for (m, k) in [
            (1.0, 0.1),
            (-0.1, 0.1),
            (f64::NAN, 0.1),
            (0.5, -1.0),
            (0.5, f64::INFINITY),
        ] {
            assert!(aic(&b, m, k, Symmetry::Free, Numerator::Quartic).is_err());
        }
        let mut bad = b.clone();
        bad[0].corners[1][1] = bad[0].corners[0][1];
        assert!(aic(&bad, 0.0, 0.0, Symmetry::Free, Numerator::Quartic).is_err());
        assert!(aic(&[], 0.0, 0.0, Symmetry::Free, Numerator::Quartic).is_err());
    }

    #[test]
    fn box_points() {
        let b = DlmBox {
            corners: [[0.0, 0.0], [1.0, 2.0], [2.0, 2.0], [2.0, 0.0]],
        };
        assert!((b.area() - 3.0).abs() < 1e-14);
        // Chords 2 (inboard) and 1 (outboard): 1/4-chord x 0.5 and 1.25, mid-chord line 0.5 → 2.
        assert_eq!(b.load_point(), [0.875, 1.0]);
        assert_eq!(b.collocation_point(), [1.625, 1.0]);
    }
}
