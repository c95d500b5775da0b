//! Flutter and divergence in modal coordinates q = Φη (mass-normalised, so M̂ = I, K̂ = Ω²).
//!
//! **p-k** (Hassig 1971): for each branch and speed, iterate on ω until it matches the
//! imaginary part of the chosen root p of
//! `[p² I + p (Ĉ_s + A_I(ω)/ω) + Ω² + A_R(ω)] η = 0`, A = A_R + i A_I the aerodynamic operator at
//! the current ω = Im p. Roots are followed from speed to speed by eigenvector continuity: each
//! speed starts Newton's method on the p-k condition (with dA/dω in its Jacobian) from the
//! previous speed's root and eigenvector, with a full eigen solve and complex-MAC selection as
//! the fallback, so branches keep their identity where frequencies cross, and an overdamped
//! (real) root is followed down to divergence (the solver is in pk.rs). Branches run in
//! parallel (rayon). Damping ratio ζ = −Re p / |p|; **negative ζ = unstable**.
//!
//! **k** (V-g): at each reduced frequency k, harmonic motion needs the artificial structural
//! damping g of `(1 + i g) Ω² η = ω² (I − Â(k)) η` with A(iω) = ω² Â(k); g > 0 means unstable.
//! Reported as ζ = −g/2 so both methods share the sign convention.
//!
//! **Divergence** (the static problem (K + ρU² K̂_s) q = 0) is in divergence.rs.

use faer::{Mat, c64};

use std::sync::Arc;

use super::operator::AeroOperator;
use crate::damping::DampingMatrix;
use crate::error::Error;
use crate::modal::Modes;

/// Continuity of one re-tracking step: the eigenvector's MAC with the previous step's at least
/// this, and |Δp| at most [`TRACK_MAX_DP`] × max(|p|, 1 % of the branch's structural ω).
pub const TRACK_MIN_MAC: f64 = 0.9;
/// See [`TRACK_MIN_MAC`].
pub const TRACK_MAX_DP: f64 = 0.1;
/// Most solves one re-tracking may take before it gives up (the crossing is then unresolved).
pub const MAX_TRACK_SOLVES: usize = 400;
/// A refined crossing is a smooth flutter crossing when ζ changes by at most this across the
/// final bracket (width = the speed tolerance); a larger change is a root that jumped.
pub const MAX_BRACKET_ZETA_STEP: f64 = 0.02;

/// Frequency at which the aerodynamics of a root p are evaluated: ω = |Im p|, but no less than
/// 1 % of |p|. Strip theory is a harmonic theory; for a nearly real (overdamped) root its
/// A_I/ω term grows like ln k as ω → 0 and the p-k iteration has no fixed point, so such roots
/// see the aerodynamics of a slow oscillation at |p|/100 instead.
pub const MIN_AERO_OMEGA_FRACTION: f64 = 0.01;

/// One root followed across speed.
#[derive(Debug, Clone)]
pub struct Branch {
    /// Index of the structural mode the branch starts from (0-based).
    pub mode: usize,
    pub label: String,
    pub speed_m_s: Vec<f64>,
    pub omega_rad_s: Vec<f64>,
    /// Damping ratio ζ (negative = unstable).
    pub damping: Vec<f64>,
    /// Reduced frequency k = ω b_ref / U.
    pub k: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct FlutterPoint {
    pub speed_m_s: f64,
    pub omega_rad_s: f64,
    pub k: f64,
    pub branch: usize,
    pub label: String,
}

/// What a sweep found besides its refined flutter points: everything a bare "no flutter" would
/// hide. Branch indices are 0-based like [`FlutterPoint::branch`].
#[derive(Debug, Clone, PartialEq)]
pub enum Finding {
    /// ζ < 0 on this branch already at the lowest speed of the sweep: its flutter (or
    /// divergence) speed lies below the sweep. `crossing_m_s` is that speed where the method
    /// found it anyway (the k method covers lower speeds than the sweep).
    UnstableAtLowest {
        branch: usize,
        label: String,
        speed_m_s: f64,
        damping: f64,
        omega_rad_s: f64,
        crossing_m_s: Option<f64>,
    },
    /// A real (non-oscillatory) root crossing zero: static divergence as the dynamic method
    /// sees it, refined like a flutter point.
    RealRootCrossing {
        branch: usize,
        label: String,
        speed_m_s: f64,
    },
    /// The branch becomes stable again (ζ from < 0 to ≥ 0) at this speed.
    Restabilises {
        branch: usize,
        label: String,
        speed_m_s: f64,
        omega_rad_s: f64,
    },
    /// ζ changes sign between two speeds of the sweep but the root could not be re-tracked
    /// continuously from the stable side: the instability is real (some root is unstable at
    /// `unstable_m_s`), its onset speed is not known.
    Unresolved {
        branch: usize,
        label: String,
        stable_m_s: f64,
        unstable_m_s: f64,
        reason: String,
    },
    /// The branch's root could not be followed continuously from `speed_m_s` on (it jumped, or
    /// it converged to the root another branch holds): its values from there may belong to
    /// another branch, and a crossing on it may be missed or misattributed.
    TrackingLost {
        branch: usize,
        label: String,
        speed_m_s: f64,
        reason: String,
    },
    /// A flutter point the doublet lattice does not resolve: its box chord exceeds 0.08 of the
    /// wavelength 2πU(1 − M²)/ω of the flow's oscillation at the point's k (MSC Nastran
    /// Aeroelastic Analysis User's Guide: "box chord < 0.08 V/f", ≥ 12.5 boxes per wavelength).
    /// Not a flutter speed: the next resolved point is (JSON `resolved_by_lattice`: false).
    UnresolvedByLattice {
        branch: usize,
        label: String,
        speed_m_s: f64,
        omega_rad_s: f64,
        k: f64,
        /// The largest chordwise box length of the lattice (m).
        box_chord_m: f64,
        /// 2πU(1 − M²)/ω at the point (m).
        wavelength_m: f64,
        /// The aero.dlm.chordwise_panels that would resolve the point.
        chordwise_panels_needed: usize,
        /// The largest box span of the lattice (m): the kernel's spanwise phase ωΔy/U must be
        /// resolved across a box as the chordwise one is.
        box_span_m: f64,
        /// The aero.dlm.spanwise_panels that would resolve the point (the case's when its box
        /// span already does).
        spanwise_panels_needed: usize,
    },
}

impl Finding {
    pub fn branch(&self) -> usize {
        match self {
            Finding::UnstableAtLowest { branch, .. }
            | Finding::RealRootCrossing { branch, .. }
            | Finding::Restabilises { branch, .. }
            | Finding::Unresolved { branch, .. }
            | Finding::TrackingLost { branch, .. }
            | Finding::UnresolvedByLattice { branch, .. } => *branch,
        }
    }
    pub fn label(&self) -> &str {
        match self {
            Finding::UnstableAtLowest { label, .. }
            | Finding::RealRootCrossing { label, .. }
            | Finding::Restabilises { label, .. }
            | Finding::Unresolved { label, .. }
            | Finding::TrackingLost { label, .. }
            | Finding::UnresolvedByLattice { label, .. } => label,
        }
    }
    /// A short machine name: `unstable_at_lowest_speed`, `real_root_crossing`,
    /// `restabilises`, `unresolved_crossing`, `tracking_lost`, `unresolved_by_lattice`.
    pub fn kind(&self) -> &'static str {
        match self {
            Finding::UnstableAtLowest { .. } => "unstable_at_lowest_speed",
            Finding::RealRootCrossing { .. } => "real_root_crossing",
            Finding::Restabilises { .. } => "restabilises",
            Finding::Unresolved { .. } => "unresolved_crossing",
            Finding::TrackingLost { .. } => "tracking_lost",
            Finding::UnresolvedByLattice { .. } => "unresolved_by_lattice",
        }
    }
    /// Whether the user must be warned: the flutter speed is unknown (below the sweep or not
    /// resolved).
    pub fn is_warning(&self) -> bool {
        matches!(
            self,
            Finding::UnstableAtLowest { .. }
                | Finding::Unresolved { .. }
                | Finding::TrackingLost { .. }
                | Finding::UnresolvedByLattice { .. }
        )
    }
    /// One sentence for the text output and the warnings.
    pub fn message(&self) -> String {
        let who = format!("branch {} ({})", self.branch() + 1, self.label());
        match self {
            Finding::UnstableAtLowest {
                speed_m_s,
                damping,
                omega_rad_s,
                crossing_m_s,
                ..
            } => {
                let at = match crossing_m_s {
                    Some(u) => format!("; it crosses ζ = 0 at {u:.3} m/s, below the sweep"),
                    None if *omega_rad_s <= 0.0 => {
                        "; a real root: divergence speed below the sweep".to_string()
                    }
                    None => "; flutter speed below the sweep".to_string(),
                };
                let zeta = if damping.is_finite() {
                    format!("ζ = {damping:.4}, ")
                } else {
                    String::new()
                };
                format!(
                    "{who} unstable at the lowest speed {speed_m_s} m/s ({zeta}{omega_rad_s:.3} rad/s){at}"
                )
            }
            Finding::RealRootCrossing { speed_m_s, .. } => {
                format!("{who}: a real root crosses zero at {speed_m_s:.3} m/s (static divergence)")
            }
            Finding::Restabilises {
                speed_m_s,
                omega_rad_s,
                ..
            } => format!("{who} stable again from {speed_m_s:.3} m/s ({omega_rad_s:.3} rad/s)"),
            Finding::Unresolved {
                stable_m_s,
                unstable_m_s,
                reason,
                ..
            } => format!(
                "{who}: ζ changes sign between {stable_m_s} and {unstable_m_s} m/s but the crossing could not be resolved ({reason}); refine the speed grid"
            ),
            Finding::TrackingLost {
                speed_m_s, reason, ..
            } => format!(
                "{who}: tracking lost from {speed_m_s} m/s ({reason}); its values from there may belong to another branch; refine the speed grid or start the sweep lower"
            ),
            Finding::UnresolvedByLattice {
                speed_m_s,
                omega_rad_s,
                k,
                box_chord_m,
                wavelength_m,
                chordwise_panels_needed,
                box_span_m,
                spanwise_panels_needed,
                ..
            } => {
                let allowed = LATTICE_BOX_FRACTION * wavelength_m;
                let mut too_big = Vec::new();
                if *box_chord_m > allowed {
                    too_big.push(format!("box chord {box_chord_m:.4} m"));
                }
                if *box_span_m > allowed {
                    too_big.push(format!("box span {box_span_m:.4} m"));
                }
                let verb = if too_big.len() > 1 {
                    "exceed"
                } else {
                    "exceeds"
                };
                format!(
                    "{who}: the instability at {speed_m_s:.3} m/s ({omega_rad_s:.3} rad/s, k = {k:.4}) is not resolved by the doublet lattice: its {} {verb} 0.08 of the wavelength 2πU(1 − M²)/ω = {wavelength_m:.4} m (MSC Nastran: box chord < 0.08 V/f; the kernel varies across the box span on the same scale); not reported as a flutter speed; aero.dlm.chordwise_panels = {chordwise_panels_needed}, spanwise_panels = {spanwise_panels_needed} would resolve it",
                    too_big.join(" and ")
                )
            }
        }
    }
}

/// The box chord must be below this fraction of the wavelength of the flow's oscillation: MSC
/// Nastran Aeroelastic Analysis User's Guide, doublet-lattice modelling guidelines ("the box
/// chord should be less than 0.08 × V/f"), i.e. at least 12.5 boxes per wavelength.
pub const LATTICE_BOX_FRACTION: f64 = 0.08;

/// λ = 2πU/ω = 2π b/k (times 1 − M² in compressible flow): the 2π of the wavelength.
const LATTICE_WAVELENGTH_FACTOR: f64 = 2.0 * std::f64::consts::PI;

/// The highest reduced frequency k = ωb/U a lattice of chordwise box length `box_chord_m`
/// resolves at Mach `mach`: Δx ≤ 0.08 λ with λ = 2πU(1 − M²)/ω, i.e.
/// k ≤ 0.08 · 2π b (1 − M²) / Δx. The factor 1 − M² shortens the wavelength as the kernel's
/// phase ω(x₀ − MR)/(Uβ²) does (β² = 1 − M²; Albano & Rodden 1969): conservative, and
/// NASTRAN's V/f at M = 0.
pub fn lattice_k_limit(box_chord_m: f64, b_ref_m: f64, mach: f64) -> f64 {
    LATTICE_BOX_FRACTION * LATTICE_WAVELENGTH_FACTOR * b_ref_m * (1.0 - mach * mach) / box_chord_m
}

/// The doublet lattice's box sizes, for the resolution check of its flutter points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeBoxes {
    /// The largest chordwise box length (m) and the case's chordwise_panels.
    pub chord_m: f64,
    pub chordwise_panels: usize,
    /// The largest box span (m) and the case's spanwise_panels.
    pub span_m: f64,
    pub spanwise_panels: usize,
    /// The smallest and largest box aspect ratio (span/chord of each box).
    pub aspect_ratios: (f64, f64),
}

/// Box aspect ratio (span/chord) above which the lattice warns: MSC Nastran's doublet-lattice
/// modelling guidelines keep boxes near square (aspect ratio below about 3), since the
/// kernel's spanwise integration over the box is a parabola (quartic) fitted to three (five)
/// points of it.
pub const LATTICE_MAX_ASPECT_RATIO: f64 = 3.0;

impl LatticeBoxes {
    /// The highest reduced frequency the lattice resolves: [`lattice_k_limit`] of the larger of
    /// the box chord and span.
    pub fn k_limit(&self, b_ref_m: f64, mach: f64) -> f64 {
        lattice_k_limit(self.chord_m.max(self.span_m), b_ref_m, mach)
    }

    /// The warning for boxes far from square, if any: the box aspect ratios (each box's span
    /// over its chord) outside 1/3..3.
    pub fn aspect_warning(&self) -> Option<String> {
        let (lo, hi) = self.aspect_ratios;
        let ok = 1.0 / LATTICE_MAX_ASPECT_RATIO..=LATTICE_MAX_ASPECT_RATIO;
        let worst = if !ok.contains(&hi) {
            hi
        } else if !ok.contains(&lo) {
            lo
        } else {
            return None;
        };
        Some(format!(
            "doublet-lattice boxes of aspect ratio {lo:.3} to {hi:.3} (span/chord of each box): MSC Nastran's guidelines keep box aspect ratios between 1/3 and 3; about aero.dlm.spanwise_panels = {} would bring the worst ({worst:.3}) to 1",
            ((self.spanwise_panels as f64) * worst).ceil().max(1.0) as usize
        ))
    }
}

/// The result of a flutter sweep.
#[derive(Debug, Clone)]
pub struct FlutterSweep {
    pub branches: Vec<Branch>,
    /// Refined flutter onsets (ζ from ≥ 0 to < 0 on an oscillatory root), ascending speed.
    pub points: Vec<FlutterPoint>,
    /// Every other sign change and every branch unstable at the lowest speed.
    pub findings: Vec<Finding>,
    /// The speed range the result covers (m/s).
    pub range_m_s: (f64, f64),
}

impl FlutterSweep {
    /// True only when every branch is stable (ζ ≥ 0) at every speed and nothing crossed: the
    /// only case in which "no flutter" may be said.
    pub fn stable_everywhere(&self) -> bool {
        self.points.is_empty()
            && self.findings.is_empty()
            && self.branches.iter().all(|b| {
                b.speed_m_s
                    .iter()
                    .zip(&b.damping)
                    .filter(|(u, _)| (self.range_m_s.0..=self.range_m_s.1).contains(*u))
                    .all(|(_, z)| *z >= 0.0)
            })
    }
    /// The findings the user must see on stderr.
    pub fn warnings(&self) -> Vec<String> {
        self.findings
            .iter()
            .filter(|f| f.is_warning())
            .map(Finding::message)
            .collect()
    }
    /// The lowest speed at which the sweep knows the wing is unstable by flutter: a refined
    /// point, or the lowest speed of the sweep when an oscillatory branch is already unstable
    /// there (`below_sweep` true).
    pub fn first_instability(&self) -> Option<(f64, bool)> {
        let low = self
            .findings
            .iter()
            .filter_map(|f| match f {
                Finding::UnstableAtLowest {
                    speed_m_s,
                    omega_rad_s,
                    ..
                } if *omega_rad_s > 0.0 => Some(*speed_m_s),
                _ => None,
            })
            .fold(f64::INFINITY, f64::min);
        if low.is_finite() {
            return Some((low, true));
        }
        self.points.first().map(|p| (p.speed_m_s, false))
    }
    /// One word for the whole sweep, in this order of precedence: `unstable_at_lowest_speed`
    /// (an oscillatory branch is unstable at the lowest speed), `flutter` (the lowest
    /// instability is a refined flutter point), `unresolved` (a sign change could not be
    /// refined below any flutter point), `real_root_crossing` (only a real root crosses zero:
    /// divergence), `stable` (every branch stable at every speed).
    pub fn status(&self) -> &'static str {
        if matches!(self.first_instability(), Some((_, true))) {
            return "unstable_at_lowest_speed";
        }
        let first_unresolved = self
            .findings
            .iter()
            .filter_map(|f| match f {
                Finding::Unresolved {
                    stable_m_s,
                    unstable_m_s,
                    ..
                } => Some(stable_m_s.min(*unstable_m_s)),
                _ => None,
            })
            .fold(f64::INFINITY, f64::min);
        match self.points.first() {
            Some(p) if p.speed_m_s <= first_unresolved => "flutter",
            _ if first_unresolved.is_finite() => "unresolved",
            Some(_) => "flutter",
            None if self.stable_everywhere() => "stable",
            None if self
                .findings
                .iter()
                .any(|f| matches!(f, Finding::UnstableAtLowest { .. })) =>
            {
                "unstable_at_lowest_speed"
            }
            // Only points the lattice cannot resolve: whether the wing flutters is not known.
            None if self
                .findings
                .iter()
                .any(|f| matches!(f, Finding::UnresolvedByLattice { .. })) =>
            {
                "unresolved"
            }
            None => "real_root_crossing",
        }
    }

    /// Moves the flutter points at a reduced frequency above the highest k the doublet
    /// lattice resolves ([`LatticeBoxes::k_limit`]: its box chord and its box span within 0.08
    /// of the wavelength) into [`Finding::UnresolvedByLattice`], and so the oscillatory branches
    /// unstable at the lowest speed at such a k (at their crossing speed when known): the
    /// points left are the flutter result. `boxes`, `b_ref_m` and `mach` describe the lattice;
    /// resolved points and every other finding are untouched.
    pub fn flag_unresolved_by_lattice(&mut self, boxes: &LatticeBoxes, b_ref_m: f64, mach: f64) {
        let k_limit = boxes.k_limit(b_ref_m, mach);
        let flag = |branch: usize, label: String, speed_m_s: f64, omega_rad_s: f64, k: f64| {
            let wavelength_m = LATTICE_WAVELENGTH_FACTOR * b_ref_m * (1.0 - mach * mach) / k;
            let allowed = LATTICE_BOX_FRACTION * wavelength_m;
            // Δx ∝ 1/panels: n·Δx/allowed panels bring the box chord to the bound (likewise
            // the span); a dimension already within it keeps its count.
            let needed = |panels: usize, size: f64| {
                if size > allowed {
                    ((panels as f64 * size / allowed).ceil() as usize).max(panels + 1)
                } else {
                    panels
                }
            };
            Finding::UnresolvedByLattice {
                branch,
                label,
                speed_m_s,
                omega_rad_s,
                k,
                box_chord_m: boxes.chord_m,
                wavelength_m,
                chordwise_panels_needed: needed(boxes.chordwise_panels, boxes.chord_m),
                box_span_m: boxes.span_m,
                spanwise_panels_needed: needed(boxes.spanwise_panels, boxes.span_m),
            }
        };
        let (bad, good): (Vec<FlutterPoint>, Vec<FlutterPoint>) = std::mem::take(&mut self.points)
            .into_iter()
            .partition(|p| p.k > k_limit);
        self.points = good;
        for f in &mut self.findings {
            if let Finding::UnstableAtLowest {
                branch,
                label,
                speed_m_s,
                omega_rad_s,
                crossing_m_s,
                ..
            } = f
            {
                let u = crossing_m_s.unwrap_or(*speed_m_s);
                let k = *omega_rad_s * b_ref_m / u;
                if *omega_rad_s > 0.0 && k > k_limit {
                    *f = flag(*branch, std::mem::take(label), u, *omega_rad_s, k);
                }
            }
        }
        for p in bad {
            let f = flag(p.branch, p.label, p.speed_m_s, p.omega_rad_s, p.k);
            self.findings.push(f);
        }
    }

    /// The result restricted to speeds `u_lo..=u_hi` (the k method's branches span other
    /// speeds): a flutter point below `u_lo` on a branch that does not restabilise before
    /// `u_lo` becomes [`Finding::UnstableAtLowest`] with its crossing speed; points and findings
    /// above `u_hi` are dropped.
    pub fn within(mut self, u_lo: f64, u_hi: f64) -> FlutterSweep {
        let mut findings = Vec::new();
        for p in self.points.iter().filter(|p| p.speed_m_s < u_lo) {
            let recovered = self.findings.iter().any(|f| {
                matches!(f, Finding::Restabilises { branch, speed_m_s, .. }
                    if *branch == p.branch && *speed_m_s > p.speed_m_s && *speed_m_s <= u_lo)
            });
            if !recovered {
                findings.push(Finding::UnstableAtLowest {
                    branch: p.branch,
                    label: p.label.clone(),
                    speed_m_s: u_lo,
                    damping: f64::NAN,
                    omega_rad_s: p.omega_rad_s,
                    crossing_m_s: Some(p.speed_m_s),
                });
            }
        }
        let inside = |u: f64| (u_lo..=u_hi).contains(&u);
        self.points.retain(|p| inside(p.speed_m_s));
        findings.extend(self.findings.into_iter().filter(|f| match f {
            Finding::RealRootCrossing { speed_m_s, .. }
            | Finding::Restabilises { speed_m_s, .. }
            | Finding::UnresolvedByLattice { speed_m_s, .. } => inside(*speed_m_s),
            Finding::UnstableAtLowest { speed_m_s, .. } => *speed_m_s <= u_hi,
            Finding::Unresolved { stable_m_s, .. } => *stable_m_s <= u_hi,
            Finding::TrackingLost { speed_m_s, .. } => *speed_m_s <= u_hi,
        }));
        self.findings = findings;
        self.range_m_s = (u_lo, u_hi);
        self
    }
    pub(super) fn sort(&mut self) {
        self.points
            .sort_by(|a, b| a.speed_m_s.total_cmp(&b.speed_m_s));
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Pk,
    K,
}

/// The in-vacuo basis of a flutter problem: mass-normalised coordinates (M̂ = I, K̂ = Ω²), their
/// frequencies and the labels their branches carry. The structural modes ([`Self::of_modes`]),
/// or the coupled modes of the wing with its flaps on hinge springs
/// ([`crate::aero::flap_dof::FlapDofs`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FlutterBasis {
    pub omega_rad_s: Vec<f64>,
    /// Branch labels, one per coordinate: `1B bending`, `flap1 hinge`.
    pub labels: Vec<String>,
}

impl FlutterBasis {
    /// The structural modes as the basis: labels `{name} {family}` (`1B bending`).
    pub fn of_modes(modes: &Modes) -> FlutterBasis {
        FlutterBasis {
            omega_rad_s: modes.omega_rad_s.clone(),
            labels: (0..modes.len())
                .map(|m| format!("{} {}", modes.names[m], modes.labels[m].as_str()))
                .collect(),
        }
    }
    pub fn len(&self) -> usize {
        self.omega_rad_s.len()
    }
    pub fn is_empty(&self) -> bool {
        self.omega_rad_s.is_empty()
    }
}

/// The modal flutter problem: any aerodynamic theory ([`AeroOperator`]) in a mass-normalised
/// basis ([`FlutterBasis`]). It owns (shares) its parts, so one problem serves many densities
/// and threads.
#[derive(Clone)]
pub struct FlutterProblem {
    pub aero: Arc<dyn AeroOperator>,
    pub basis: Arc<FlutterBasis>,
    /// Modal viscous damping Φᵀ C Φ (zeros when undamped).
    pub damping: Mat<f64>,
    /// Hysteretic structural damping g (k method; p-k treats it as g·Ω²/ω damping).
    pub g: f64,
    pub rho: f64,
}

/// State of one root: frequency and eigenvector (displacement part).
#[derive(Clone)]
pub(super) struct Root {
    pub(super) p: c64,
    pub(super) omega: f64,
    pub(super) zeta: f64,
    pub(super) vec: Vec<c64>,
}

impl Root {
    pub(super) fn new(p: c64, vec: Vec<c64>) -> Root {
        Root {
            p,
            omega: p.im,
            zeta: -p.re / p.norm(),
            vec,
        }
    }
}

/// A sign change of ζ refined by the p-k bisection (pk.rs).
pub(super) enum Crossing {
    Flutter { speed: f64, omega: f64 },
    RealRoot { speed: f64 },
    Unresolved(String),
}

pub(super) fn mac(a: &[c64], b: &[c64]) -> f64 {
    let ab: c64 = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let aa: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let bb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    ab.norm_sqr() / (aa * bb)
}

impl FlutterProblem {
    /// The undamped problem of `aero` in the basis of `modes` at density ρ (kg/m³); refused when
    /// the operator's basis is not the modes' or ρ is negative or not finite.
    pub fn new(
        aero: Arc<dyn AeroOperator>,
        modes: Arc<Modes>,
        rho_kg_m3: f64,
    ) -> Result<FlutterProblem, Error> {
        Self::in_basis(aero, Arc::new(FlutterBasis::of_modes(&modes)), rho_kg_m3)
    }

    /// [`Self::new`] in any mass-normalised basis (the coupled wing–flap modes).
    pub fn in_basis(
        aero: Arc<dyn AeroOperator>,
        basis: Arc<FlutterBasis>,
        rho_kg_m3: f64,
    ) -> Result<FlutterProblem, Error> {
        if aero.dim() != basis.len() {
            return Err(Error::input(
                "aero",
                format!(
                    "the aerodynamic operator has {} generalized coordinates, the basis {}",
                    aero.dim(),
                    basis.len()
                ),
            ));
        }
        if !(rho_kg_m3 >= 0.0 && rho_kg_m3.is_finite()) {
            return Err(Error::input(
                "density_kg_m3",
                format!("must be >= 0 kg/m³, got {rho_kg_m3}"),
            ));
        }
        let n = basis.len();
        Ok(FlutterProblem {
            aero,
            basis,
            damping: Mat::zeros(n, n),
            g: 0.0,
            rho: rho_kg_m3,
        })
    }

    /// With modal viscous damping Φᵀ C Φ (r × r) and hysteretic g ≥ 0.
    pub fn with_damping(mut self, damping: Mat<f64>, g: f64) -> Result<FlutterProblem, Error> {
        let n = self.n();
        if damping.nrows() != n || damping.ncols() != n {
            return Err(Error::input(
                "damping",
                format!(
                    "modal damping is {}×{}, the basis has {n} modes",
                    damping.nrows(),
                    damping.ncols()
                ),
            ));
        }
        if !(g >= 0.0 && g.is_finite()) || damping.norm_max().is_nan() {
            return Err(Error::input(
                "damping",
                format!("structural damping g must be finite and >= 0, got {g}"),
            ));
        }
        self.damping = damping;
        self.g = g;
        Ok(self)
    }

    pub(super) fn n(&self) -> usize {
        self.basis.len()
    }

    pub(super) fn empty_branch(&self, mode: usize) -> Branch {
        let label = self.basis.labels[mode].clone();
        Branch {
            mode,
            label,
            speed_m_s: vec![],
            omega_rad_s: vec![],
            damping: vec![],
            k: vec![],
        }
    }

    pub(super) fn start(&self, mode: usize) -> Root {
        let n = self.n();
        let w = self.basis.omega_rad_s[mode];
        let vec = (0..n)
            .map(|i| c64::new(if i == mode { 1.0 } else { 0.0 }, 0.0))
            .collect();
        Root {
            p: c64::new(0.0, w),
            omega: w,
            zeta: 0.0,
            vec,
        }
    }
    /// g and ω of every root of the V-g problem at reduced frequency k.
    fn k_roots(&self, k: f64) -> Result<Vec<(f64, f64, Vec<c64>)>, Error> {
        let n = self.n();
        // A(iω) = ω² Â(k): evaluate at ω = 1, U = b_ref/k.
        let u = self.aero.b_ref_m() / k;
        let a = self.aero.try_evaluate(self.rho, u, 1.0)?;
        let m = Mat::from_fn(n, n, |i, j| {
            let id = if i == j { 1.0 } else { 0.0 };
            (c64::new(id, 0.0) - a[(i, j)]) / self.basis.omega_rad_s[i].powi(2)
        });
        let evd = m.eigen().map_err(|_| Error::NoConvergence {
            what: "k-method eigenvalues".into(),
        })?;
        let (s, v) = (evd.S(), evd.U());
        Ok((0..n)
            .filter(|&i| s[i].re > 0.0)
            .map(|i| {
                let omega = 1.0 / s[i].re.sqrt();
                let g = s[i].im / s[i].re;
                (g, omega, (0..n).map(|r| v[(r, i)]).collect())
            })
            .collect())
    }

    /// k-method sweep, k descending from `k_hi` to `k_lo` (speed ascending); flutter where
    /// g crosses the structural g from below, refined by bisection on k to `tol_m_s` in speed;
    /// a crossing back is a [`Finding::Restabilises`], a branch above the structural g at `k_hi`
    /// a [`Finding::UnstableAtLowest`]. See [`FlutterSweep::within`] to restrict the result
    /// to a speed range.
    pub fn k_method(
        &self,
        k_hi: f64,
        k_lo: f64,
        points_n: usize,
        tol_m_s: f64,
    ) -> Result<FlutterSweep, Error> {
        let n = self.n();
        let ks: Vec<f64> = (0..points_n)
            .map(|i| k_hi * (k_lo / k_hi).powf(i as f64 / (points_n - 1) as f64))
            .collect();
        let mut branches: Vec<Branch> = (0..n).map(|mode| self.empty_branch(mode)).collect();
        let mut prev: Vec<Vec<c64>> = (0..n).map(|m| self.start(m).vec).collect();
        let mut prev_g = vec![f64::NAN; n];
        let mut points = Vec::new();
        let mut findings = Vec::new();
        for (ik, &k) in ks.iter().enumerate() {
            let roots = self.k_roots(k)?;
            let mut used = vec![false; roots.len()];
            for br in 0..n {
                let Some((best, _)) = roots
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| !used[*i])
                    .map(|(i, r)| (i, mac(&r.2, &prev[br])))
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                else {
                    continue;
                };
                used[best] = true;
                let (g, omega, vec) = roots[best].clone();
                let u = omega * self.aero.b_ref_m() / k;
                // Unstable ⇔ the required damping exceeds the structure's (g > g_s); g = g_s is
                // neutral and counts as stable, as ζ = 0 does in p-k.
                if ik == 0 && g - self.g > 0.0 {
                    findings.push(Finding::UnstableAtLowest {
                        branch: br,
                        label: branches[br].label.clone(),
                        speed_m_s: u,
                        damping: -g / 2.0,
                        omega_rad_s: omega,
                        crossing_m_s: None,
                    });
                }
                if ik > 0 && prev_g[br] - self.g <= 0.0 && g - self.g > 0.0 {
                    points.push(self.refine_k(
                        br,
                        &branches[br].label,
                        ks[ik - 1],
                        k,
                        &prev[br],
                        tol_m_s,
                    )?);
                }
                if ik > 0 && prev_g[br] - self.g > 0.0 && g - self.g <= 0.0 {
                    let f =
                        self.refine_k(br, &branches[br].label, k, ks[ik - 1], &prev[br], tol_m_s)?;
                    findings.push(Finding::Restabilises {
                        branch: br,
                        label: f.label,
                        speed_m_s: f.speed_m_s,
                        omega_rad_s: f.omega_rad_s,
                    });
                }
                prev_g[br] = g;
                prev[br] = vec;
                let b = &mut branches[br];
                b.speed_m_s.push(u);
                b.omega_rad_s.push(omega);
                b.damping.push(-g / 2.0);
                b.k.push(k);
            }
        }
        let range_m_s = branches
            .iter()
            .flat_map(|b| b.speed_m_s.iter().copied())
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), u| {
                (lo.min(u), hi.max(u))
            });
        let mut out = FlutterSweep {
            branches,
            points,
            findings,
            range_m_s,
        };
        out.sort();
        Ok(out)
    }

    fn refine_k(
        &self,
        branch: usize,
        label: &str,
        mut k_stable: f64,
        mut k_unstable: f64,
        vec: &[c64],
        tol: f64,
    ) -> Result<FlutterPoint, Error> {
        let pick = |k: f64| -> Result<(f64, f64), Error> {
            let roots = self.k_roots(k)?;
            let r = roots
                .into_iter()
                .max_by(|a, b| mac(&a.2, vec).total_cmp(&mac(&b.2, vec)))
                .ok_or(Error::NoConvergence {
                    what: "k-method root".into(),
                })?;
            Ok((r.0, r.1))
        };
        let (mut g_s, mut w_s) = pick(k_stable)?;
        let (mut g_u, mut w_u) = pick(k_unstable)?;
        for _ in 0..60 {
            let speed_gap = (w_u * self.aero.b_ref_m() / k_unstable
                - w_s * self.aero.b_ref_m() / k_stable)
                .abs();
            if speed_gap <= tol {
                break;
            }
            let mid = (k_stable * k_unstable).sqrt();
            let (g, w) = pick(mid)?;
            if g - self.g <= 0.0 {
                (k_stable, g_s, w_s) = (mid, g, w);
            } else {
                (k_unstable, g_u, w_u) = (mid, g, w);
            }
        }
        let f = if g_s != g_u {
            (self.g - g_s) / (g_u - g_s)
        } else {
            0.5
        };
        let k = k_stable + f * (k_unstable - k_stable);
        let omega = w_s + f * (w_u - w_s);
        Ok(FlutterPoint {
            speed_m_s: omega * self.aero.b_ref_m() / k,
            omega_rad_s: omega,
            k,
            branch,
            label: label.to_string(),
        })
    }
}

// The JSON forms of the flutter results (`flexwing flutter --json`, the Python package): the
// field names users' scripts read. Branch numbers are 1-based there, as in every table.
use serde::ser::{Serialize, SerializeMap, Serializer};

impl Serialize for FlutterPoint {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(6))?;
        m.serialize_entry("speed_m_s", &self.speed_m_s)?;
        m.serialize_entry("omega_rad_s", &self.omega_rad_s)?;
        m.serialize_entry("f_hz", &(self.omega_rad_s / (2.0 * std::f64::consts::PI)))?;
        m.serialize_entry("k", &self.k)?;
        m.serialize_entry("branch", &(self.branch + 1))?;
        m.serialize_entry("label", &self.label)?;
        m.end()
    }
}

impl Serialize for Branch {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(6))?;
        m.serialize_entry("branch", &(self.mode + 1))?;
        m.serialize_entry("label", &self.label)?;
        m.serialize_entry("speed_m_s", &self.speed_m_s)?;
        m.serialize_entry("omega_rad_s", &self.omega_rad_s)?;
        m.serialize_entry("damping", &self.damping)?;
        m.serialize_entry("k", &self.k)?;
        m.end()
    }
}

/// `kind`, 1-based `branch`, `label`, `message`, `warning`, then the finding's own numbers.
impl Serialize for Finding {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("kind", self.kind())?;
        m.serialize_entry("branch", &(self.branch() + 1))?;
        m.serialize_entry("label", self.label())?;
        m.serialize_entry("message", &self.message())?;
        m.serialize_entry("warning", &self.is_warning())?;
        match self {
            Finding::UnstableAtLowest {
                speed_m_s,
                damping,
                omega_rad_s,
                crossing_m_s,
                ..
            } => {
                m.serialize_entry("speed_m_s", speed_m_s)?;
                m.serialize_entry("damping", &damping.is_finite().then_some(*damping))?;
                m.serialize_entry("omega_rad_s", omega_rad_s)?;
                m.serialize_entry("crossing_m_s", crossing_m_s)?;
            }
            Finding::RealRootCrossing { speed_m_s, .. } => {
                m.serialize_entry("speed_m_s", speed_m_s)?;
            }
            Finding::Restabilises {
                speed_m_s,
                omega_rad_s,
                ..
            } => {
                m.serialize_entry("speed_m_s", speed_m_s)?;
                m.serialize_entry("omega_rad_s", omega_rad_s)?;
            }
            Finding::Unresolved {
                stable_m_s,
                unstable_m_s,
                reason,
                ..
            } => {
                m.serialize_entry("stable_m_s", stable_m_s)?;
                m.serialize_entry("unstable_m_s", unstable_m_s)?;
                m.serialize_entry("reason", reason)?;
            }
            Finding::TrackingLost {
                speed_m_s, reason, ..
            } => {
                m.serialize_entry("speed_m_s", speed_m_s)?;
                m.serialize_entry("reason", reason)?;
            }
            Finding::UnresolvedByLattice {
                speed_m_s,
                omega_rad_s,
                k,
                box_chord_m,
                wavelength_m,
                chordwise_panels_needed,
                box_span_m,
                spanwise_panels_needed,
                ..
            } => {
                m.serialize_entry("resolved_by_lattice", &false)?;
                m.serialize_entry("speed_m_s", speed_m_s)?;
                m.serialize_entry("omega_rad_s", omega_rad_s)?;
                m.serialize_entry("k", k)?;
                m.serialize_entry("box_chord_m", box_chord_m)?;
                m.serialize_entry("wavelength_m", wavelength_m)?;
                m.serialize_entry("chordwise_panels_needed", chordwise_panels_needed)?;
                m.serialize_entry("box_span_m", box_span_m)?;
                m.serialize_entry("spanwise_panels_needed", spanwise_panels_needed)?;
            }
        }
        m.end()
    }
}

/// Modal structural damping for the flutter problem: Φᵀ C Φ of a viscous C (g = 0), or zeros
/// and the hysteretic g.
pub fn modal_structural_damping(damping: &DampingMatrix, modes: &Modes) -> (Mat<f64>, f64) {
    match damping {
        DampingMatrix::Viscous(c) => (modes.shapes().transpose() * c * modes.shapes(), 0.0),
        DampingMatrix::Hysteretic { g } => (Mat::zeros(modes.len(), modes.len()), *g),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn branch(damping: &[f64]) -> Branch {
        Branch {
            mode: 1,
            label: "1T coupled".into(),
            speed_m_s: (0..damping.len())
                .map(|i| 100.0 + 10.0 * i as f64)
                .collect(),
            omega_rad_s: vec![70.0; damping.len()],
            damping: damping.to_vec(),
            k: vec![0.5; damping.len()],
        }
    }

    /// An unresolved crossing is a warning, and the sweep is neither "stable" nor "flutter"
    /// (its onset is unknown); a flutter point below it keeps the status `flutter`.
    #[test]
    fn unresolved_crossing_is_never_no_flutter() {
        let unresolved = Finding::Unresolved {
            branch: 1,
            label: "1T coupled".into(),
            stable_m_s: 110.0,
            unstable_m_s: 120.0,
            reason: "test".into(),
        };
        let mut r = FlutterSweep {
            branches: vec![branch(&[0.1, 0.05, -0.1])],
            points: vec![],
            findings: vec![unresolved],
            range_m_s: (100.0, 120.0),
        };
        assert!(!r.stable_everywhere());
        assert_eq!(r.status(), "unresolved");
        assert_eq!(r.warnings().len(), 1);
        assert!(r.warnings()[0].contains("between 110 and 120 m/s"));
        r.points.push(FlutterPoint {
            speed_m_s: 105.0,
            omega_rad_s: 70.0,
            k: 0.5,
            branch: 0,
            label: "1B".into(),
        });
        assert_eq!(r.status(), "flutter");
        let stable = FlutterSweep {
            branches: vec![branch(&[0.1, 0.05, 0.01])],
            points: vec![],
            findings: vec![],
            range_m_s: (100.0, 120.0),
        };
        assert!(stable.stable_everywhere());
        assert_eq!(stable.status(), "stable");
        // A negative ζ without any finding (cannot come out of pk, but never "stable").
        let odd = FlutterSweep {
            branches: vec![branch(&[0.1, -0.05, 0.01])],
            ..stable
        };
        assert!(!odd.stable_everywhere());
    }

    /// The k method's flutter point below the sweep becomes "unstable at the lowest speed" with
    /// its crossing speed; one that restabilises before the sweep starts is dropped.
    #[test]
    fn k_points_below_the_sweep_are_kept_as_findings() {
        let point = |u: f64| FlutterPoint {
            speed_m_s: u,
            omega_rad_s: 70.0,
            k: 0.5,
            branch: 1,
            label: "1T coupled".into(),
        };
        let r = FlutterSweep {
            branches: vec![],
            points: vec![point(137.0)],
            findings: vec![],
            range_m_s: (10.0, 400.0),
        }
        .within(150.0, 300.0);
        assert!(r.points.is_empty());
        assert_eq!(r.status(), "unstable_at_lowest_speed");
        assert!(matches!(
            r.findings[0],
            Finding::UnstableAtLowest {
                crossing_m_s: Some(137.0),
                ..
            }
        ));
        let r = FlutterSweep {
            branches: vec![],
            points: vec![point(120.0)],
            findings: vec![Finding::Restabilises {
                branch: 1,
                label: "1T coupled".into(),
                speed_m_s: 130.0,
                omega_rad_s: 70.0,
            }],
            range_m_s: (10.0, 400.0),
        }
        .within(150.0, 300.0);
        assert!(r.findings.is_empty() && r.points.is_empty());
    }
}
