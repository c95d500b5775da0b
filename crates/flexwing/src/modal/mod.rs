//! Modal analysis: K φ = ω² M φ (paper eq. 25).
//!
//! Two paths, chosen by [`ModalOptions::path`]:
//! - dense (small models, or many modes): the standard problem Lᵀ F L y = μ y with M = L Lᵀ and
//!   the exact flexibility F = K⁻¹ computed by statics, μ = 1/ω² (all modes);
//! - sparse (`sparse`, [`lanczos`]): shift-invert Lanczos for the lowest modes, O(N) per step.
//!
//! Both avoid factoring the assembled K, whose round-off grows like cond(K) ~ N⁴ (see
//! [`accuracy`]), and both report for each mode the better of the two Rayleigh quotients.
//!
//! Conventions of a [`Modes`] value:
//! - ascending ω (rad/s);
//! - mass-normalised shapes, Φᵀ M Φ = I;
//! - sign rule: the component of largest kinetic-energy weight, |√Mᵢᵢ φᵢ|, is positive;
//! - with the paper's penalty clamp, the artificial modes that live on the penalized root DoFs
//!   are removed: those with more than half their kinetic energy on the root DoFs *and* more
//!   than half their strain energy in the penalty springs (k_p Σ φ_i² of φᵀKφ),
//!   see [`classify_root_mode`]. Every removed mode is listed in [`Modes::dropped`] and every
//!   drop is a warning in [`Modes::warnings`], as is any mode (kept or dropped) whose
//!   classification is doubtful; nothing is dropped in silence.

pub mod accuracy;
pub mod lanczos;
mod mac;
mod soft_root;
mod sparse;

pub use mac::mac;
pub use sparse::{InverseOperator, ModalOptions, Solver, SolverPath};

use faer::{Mat, MatRef, Side};

use crate::assembly::{Dof, Structure};
use crate::error::{Error, InputError};

/// Mode families by kinetic-energy fraction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeLabel {
    Bending,
    Torsion,
    Coupled,
}

impl ModeLabel {
    pub fn as_str(self) -> &'static str {
        match self {
            ModeLabel::Bending => "bending",
            ModeLabel::Torsion => "torsion",
            ModeLabel::Coupled => "coupled",
        }
    }
}

/// A mode is `bending` (`torsion`) when at least this fraction of its kinetic energy is in the
/// (v, θ) DoFs (the φ DoFs); otherwise `coupled`.
pub const LABEL_THRESHOLD: f64 = 0.9;

/// Natural modes, ascending; see the module doc for the conventions.
#[derive(Debug, Clone)]
pub struct Modes {
    pub omega_rad_s: Vec<f64>,
    /// Mass-normalised shapes, one column per mode, rows in the DoF map's equation order.
    shapes: Mat<f64>,
    /// Kinetic-energy fraction in (v, θ): φ_bᵀ M_bb φ_b / (φ_bᵀ M_bb φ_b + φ_tᵀ M_tt φ_t).
    /// The bending–torsion cross terms 2 φ_bᵀ M_bt φ_t (a CG offset from the elastic axis, point
    /// masses with `offset`) are left out of both families, so the fractions sum to 1 and each
    /// lies in [0, 1]; for a coupled mode this differs from "the kinetic energy of the (v, θ)
    /// DoFs" φ_bᵀ (M φ)_b, which splits the cross term between the families (and can leave
    /// [0, 1]). See docs/case-file.md, "Mode families".
    pub bending_fraction: Vec<f64>,
    /// Kinetic-energy fraction in φ; bending + torsion = 1.
    pub torsion_fraction: Vec<f64>,
    pub labels: Vec<ModeLabel>,
    /// Names by dominant family in order of frequency: `1B`, `1T`, `2B`, …
    pub names: Vec<String>,
    /// ‖Kφ − ω²Mφ‖₂ / (‖K‖∞ ‖φ‖₂) for each mode: a backward error, ~ε at any mesh size.
    pub residuals: Vec<f64>,
    /// Lanczos path: ‖K⁻¹Mφ − φ/ω²‖_M ω² (the residual of the inverse problem the solver
    /// works on); NaN on the dense path.
    pub inverse_residuals: Vec<f64>,
    /// Which solver produced these modes.
    pub solver: SolverPath,
    /// Error estimates, one per mode (see [`accuracy`]).
    pub accuracy: Vec<accuracy::Accuracy>,
    /// Eigenpairs the penalty-clamp filter removed as artificial root modes.
    pub dropped: Vec<DroppedMode>,
    /// What the user must be told about the penalty-clamp filter (empty for the eliminated
    /// clamp): modes dropped, doubtful classifications.
    pub warnings: Vec<String>,
    /// How many eigenvalues of the assembled pencil lie below the first mode (a Sturm count):
    /// mode i is number `first_index + i + 1` of the full spectrum. `Some(0)` for the lowest
    /// modes, more above a Lanczos shift; `None` where the count could not be resolved.
    pub first_index: Option<usize>,
    /// The lowest eigenvalue (rad²/s²) of the operator that gave the modes (ω₁², or the lowest
    /// wing mode's with soft root springs deflated): the scale of the inverse-problem round-off.
    reference_omega2: f64,
}

/// An eigenpair removed by the penalty-clamp filter, with the energies that classified it.
#[derive(Debug, Clone, PartialEq)]
pub struct DroppedMode {
    pub omega_rad_s: f64,
    /// Kinetic-energy fraction on the penalized root DoFs.
    pub root_kinetic_fraction: f64,
    /// Strain-energy fraction in the penalty springs, k_p Σ φ_i² / φᵀKφ.
    pub root_strain_fraction: f64,
}

/// Above this fraction of kinetic and of strain energy on the root DoFs a mode is artificial.
pub const ARTIFICIAL_FRACTION: f64 = 0.5;
/// A classification is doubtful when a kept mode has more than this fraction of either energy
/// on the root DoFs, or a dropped one less than 1 − this.
pub const DOUBTFUL_FRACTION: f64 = 0.1;

/// Classifies a candidate of the penalty-clamp model by its root-energy fractions: an
/// artificial mode is the root mass oscillating on the penalty springs (kinetic fraction `r`
/// and strain fraction `s` both → 1); a wing mode barely moves the root (both → 0, ~ω²/ω_p²).
/// Returns (artificial, doubtful). No frequency threshold is involved.
pub fn classify_root_mode(r: f64, s: f64) -> (bool, bool) {
    let artificial = r > ARTIFICIAL_FRACTION && s > ARTIFICIAL_FRACTION;
    let doubtful = if artificial {
        r.min(s) < 1.0 - DOUBTFUL_FRACTION
    } else {
        r.max(s) > DOUBTFUL_FRACTION || !(r.is_finite() && s.is_finite())
    };
    (artificial, doubtful)
}

/// What the filters of both solver paths saw.
#[derive(Debug, Default)]
pub(crate) struct PenaltyFilter {
    pub dropped: Vec<DroppedMode>,
    /// (ω, r, s, dropped?) of every doubtful candidate.
    pub doubtful: Vec<(f64, f64, f64, bool)>,
}

impl PenaltyFilter {
    /// Classifies one candidate (ω², kinetic fraction, strain fraction); true = keep it.
    pub fn keep(&mut self, omega2: f64, r: f64, s: f64) -> bool {
        let (artificial, doubtful) = classify_root_mode(r, s);
        let w = omega2.max(0.0).sqrt();
        if doubtful {
            self.doubtful.push((w, r, s, artificial));
        }
        if artificial {
            self.dropped.push(DroppedMode {
                omega_rad_s: w,
                root_kinetic_fraction: r,
                root_strain_fraction: s,
            });
        }
        !artificial
    }

    fn warnings(&self, kept_top: f64) -> Vec<String> {
        let mut out = Vec::new();
        let fix = "raise [support] stiffness_factor, lower mass_factor, or use kind = \"clamped\"";
        if !self.dropped.is_empty() {
            let list = self
                .dropped
                .iter()
                .map(|d| {
                    format!(
                        "{:.6e} rad/s ({:.1} % kinetic, {:.1} % strain energy on the root)",
                        d.omega_rad_s,
                        100.0 * d.root_kinetic_fraction,
                        100.0 * d.root_strain_fraction
                    )
                })
                .collect::<Vec<_>>()
                .join(", ");
            out.push(format!(
                "penalty clamp: {} artificial root mode(s) dropped: {list}",
                self.dropped.len()
            ));
            if let Some(d) = self.dropped.iter().find(|d| d.omega_rad_s < kept_top) {
                out.push(format!(
                    "penalty clamp: the artificial mode at {:.4} rad/s lies among the wing modes \
                     (below {kept_top:.4} rad/s); the penalty does not separate the root from the \
                     wing: {fix}",
                    d.omega_rad_s
                ));
            }
        }
        for (w, r, s, dropped) in &self.doubtful {
            out.push(format!(
                "penalty clamp: the mode at {w:.4} rad/s has {:.1} % of its kinetic and {:.1} % of \
                 its strain energy on the penalized root DoFs; {} but the classification is \
                 doubtful: {fix}",
                100.0 * r,
                100.0 * s,
                if *dropped {
                    "dropped as an artificial root mode"
                } else {
                    "kept as a wing mode"
                }
            ));
        }
        out
    }
}

impl Modes {
    pub fn len(&self) -> usize {
        self.omega_rad_s.len()
    }
    pub fn is_empty(&self) -> bool {
        self.omega_rad_s.is_empty()
    }
    pub fn shapes(&self) -> MatRef<'_, f64> {
        self.shapes.as_ref()
    }
    /// Mode `mode`'s (v, θ, φ) at node `node` (0-based from the root; m, rad, rad of the
    /// mass-normalised shape); a clamped (eliminated) DoF is 0.
    pub fn shape_at(&self, dofs: &crate::assembly::DofMap, mode: usize, node: usize) -> [f64; 3] {
        [Dof::V, Dof::Theta, Dof::Phi]
            .map(|d| dofs.eq(node, d).map_or(0.0, |e| self.shapes[(e, mode)]))
    }
    /// The lowest `n` of these modes (all when `n` is larger): what a solve for `n` modes gives,
    /// to round-off, as the modes are ascending and each is found independently of the count
    /// (same sign rule). The penalty-clamp record (`dropped`, `warnings`) is kept whole.
    pub fn lowest(&self, n: usize) -> Modes {
        let n = n.min(self.len());
        Modes {
            omega_rad_s: self.omega_rad_s[..n].to_vec(),
            shapes: self.shapes.subcols(0, n).to_owned(),
            bending_fraction: self.bending_fraction[..n].to_vec(),
            torsion_fraction: self.torsion_fraction[..n].to_vec(),
            labels: self.labels[..n].to_vec(),
            names: self.names[..n].to_vec(),
            residuals: self.residuals[..n].to_vec(),
            inverse_residuals: self.inverse_residuals[..n].to_vec(),
            solver: self.solver,
            accuracy: self.accuracy[..n].to_vec(),
            dropped: self.dropped.clone(),
            warnings: self.warnings.clone(),
            first_index: self.first_index,
            reference_omega2: self.reference_omega2,
        }
    }
    /// √ of the lowest eigenvalue of the operator that gave the modes (rad/s): ω₁, or the
    /// lowest wing mode's with soft root springs deflated — the wing's own frequency scale.
    pub fn reference_omega_rad_s(&self) -> f64 {
        self.reference_omega2.max(0.0).sqrt()
    }

    pub fn f_hz(&self) -> Vec<f64> {
        self.omega_rad_s
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

/// How many wing modes a structure has (penalized root DoFs excluded); for a typical section its
/// 2 (plunge and pitch), not the lowered beam's stiff modes.
pub fn available(s: &Structure) -> usize {
    s.dofs
        .section_modes()
        .unwrap_or(s.len() - s.dofs.penalized().len())
}

/// Largest backward error a Lanczos pair may have (measured: below 3e-15 up to 10⁶ elements).
pub const MAX_BACKWARD_ERROR: f64 = 1e-10;
/// Largest backward error a dense pair may have: the accuracy the README claims of the solver
/// (the lowest modes measure ~1e-16).
pub const MAX_BACKWARD_ERROR_DENSE: f64 = 1e-8;

/// The lowest `count` modes (all of them with `None`), by the solver [`Solver::Auto`] picks.
pub fn solve(s: &Structure, count: Option<usize>) -> Result<Modes, Error> {
    solve_with(s, count, &ModalOptions::default())
}

/// The lowest `count` modes with explicit solver settings.
pub fn solve_with(
    s: &Structure,
    count: Option<usize>,
    opts: &ModalOptions,
) -> Result<Modes, Error> {
    let avail = available(s);
    let count = count.unwrap_or(avail);
    if count == 0 || count > avail {
        return Err(InputError::new(
            "count",
            format!("{count} modes requested, the model has {avail} free DoFs"),
        )
        .hint(format!("ask for 1..={avail} modes or refine the mesh"))
        .into());
    }
    if let Some(kept) = s.dofs.section_modes() {
        return section_modes(s, count, kept, opts);
    }
    let path = opts.path(s, count);
    let mut filter = PenaltyFilter::default();
    let (omega2, phi, inverse_residuals, lambda_ref) = match path {
        SolverPath::Dense => {
            if opts.shift_rad2_s2 != 0.0 {
                return Err(InputError::new(
                    "shift_hz",
                    "the dense solver returns the lowest modes and cannot honour a shift",
                )
                .hint("use the Lanczos solver (`solver`), or no `shift_hz`")
                .into());
            }
            s.check_dense("the dense eigensolver")?;
            let (w, p, lref) = match soft_root::pairs(s, count)? {
                Some(d) => (d.omega2, d.phi, d.lambda_ref),
                None => {
                    let (w, p) = dense_pairs(s, count, &mut filter)?;
                    let l1 = w[0];
                    (w, p, l1)
                }
            };
            let r = vec![f64::NAN; w.len()];
            (w, p, r, lref)
        }
        SolverPath::Lanczos(inverse) => {
            let (w, p, r) = sparse::pairs(s, count, opts, inverse, &mut filter)?;
            let l1 = w.first().copied().unwrap_or(0.0);
            (w, p, r, l1)
        }
    };
    let mut modes = finish(s, omega2, phi, inverse_residuals, lambda_ref);
    check_spectrum(&modes)?;
    let top = modes.omega_rad_s.last().copied().unwrap_or(0.0);
    modes.warnings = filter.warnings(top);
    modes.dropped = filter.dropped;
    accuracy::check_residuals(s, &mut modes, path)?;
    modes.first_index = sturm_check(s, &modes, opts.shift_rad2_s2 != 0.0)?;
    if modes.first_index.is_none() {
        modes.warnings.push(format!(
            "that no mode was missed is not verified: at this mesh ({} DoFs) the Sturm count cannot resolve the lowest modes (λ₁ within the factorization's round-off of the highest)",
            s.len()
        ));
    }

    modes.solver = path;
    modes.accuracy = accuracy::estimate(s, &modes);
    Ok(modes)
}

/// The modes of a typical section: every mode of its lowered beam (5 DoFs, the dense solver),
/// of which the lowest `kept` are the section's. The first dropped mode must lie at least
/// [`crate::model::SECTION_MODE_SEPARATION`] × above the highest kept one, else the "rigid" beam
/// takes part in the motion and the section's answer would be wrong: refused.
fn section_modes(
    s: &Structure,
    count: usize,
    kept: usize,
    opts: &ModalOptions,
) -> Result<Modes, Error> {
    let all = s.len() - s.dofs.penalized().len();
    let mut unbounded = s.clone();
    unbounded.dofs.clear_section();
    let mut full = solve_with(&unbounded, Some(all), opts)?;
    // Every eigenpair of the (5-DoF) pencil was solved, so none can be missed; the Sturm count
    // cannot confirm it here only because the 1e13 stiffness contrast of the lowered beam puts
    // the section's eigenvalues within the factorization's round-off of the beam's.
    if full.len() == all {
        full.warnings
            .retain(|w| !w.starts_with("that no mode was missed is not verified"));
        full.first_index = Some(0);
    }
    if all > kept {
        let ratio = full.omega_rad_s[kept] / full.omega_rad_s[kept - 1];
        // Negated on purpose: a NaN ratio is refused too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(ratio >= crate::model::SECTION_MODE_SEPARATION) {
            return Err(Error::NoConvergence {
                what: format!(
                    "typical section: the lowered rigid beam's first mode is only {ratio:.3e} × \
                     the section's highest ({:.6e} rad/s), less than {:.0e}: plunge and pitch \
                     are not separated from it",
                    full.omega_rad_s[kept - 1],
                    crate::model::SECTION_MODE_SEPARATION
                ),
            });
        }
    }
    let mut modes = full.lowest(count);
    // Named by the dominant motion, plunge (v) or pitch (φ), instead of the beam's 1B/1T.
    let mut seen = [0usize; 2];
    for i in 0..modes.len() {
        let k = usize::from(modes.bending_fraction[i] < 0.5);
        seen[k] += 1;
        let base = ["plunge", "pitch"][k];
        modes.names[i] = if seen[k] == 1 {
            base.to_string()
        } else {
            format!("{base}{}", seen[k])
        };
    }
    Ok(modes)
}

/// Irons' bound on the largest eigenvalue of the assembled wing: the largest λ_max(K_e, M_e)
/// over the element runs (without CG coupling). Infinite when an element mass is not definite.
fn element_lambda_max(s: &Structure) -> f64 {
    s.runs
        .iter()
        .map(|r| {
            let k = crate::element::stiffness(r.element_length_m, r.ei, r.gj);
            let m = crate::element::mass(r.element_length_m, r.m, r.j, 0.0);
            let km = Mat::from_fn(6, 6, |i, j| k[i][j]);
            let mm = Mat::from_fn(6, 6, |i, j| m[i][j]);
            let Ok(llt) = mm.llt(Side::Lower) else {
                return f64::INFINITY;
            };
            let l = llt.L().to_owned();
            // C = L⁻¹ K L⁻ᵀ: X = L⁻¹K, then L⁻¹Xᵀ (K symmetric).
            let mut x = km;
            l.solve_lower_triangular_in_place(x.as_mut());
            let mut c = x.transpose().to_owned();
            l.solve_lower_triangular_in_place(c.as_mut());
            let c = Mat::from_fn(6, 6, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
            c.self_adjoint_eigenvalues(Side::Lower)
                .ok()
                .and_then(|v| v.last().copied())
                .unwrap_or(f64::INFINITY)
        })
        .fold(0.0, f64::max)
}

/// Relative distance below an eigenvalue at which the Sturm count is taken: far above the
/// eigenvalues' errors (~1e-14 relative, the residuals above), far below the spacing of distinct
/// modes.
pub const STURM_MARGIN: f64 = 1e-7;

/// No mode lost in silence: the Sturm count ([`crate::assembly::band::sturm_count`]) of the
/// assembled pencil says how many eigenvalues lie below the first returned mode and below the
/// last. Between them there must be exactly the returned (and penalty-filtered) modes, and below
/// the first none for an unshifted solve; otherwise a mode was missed and the analysis fails.
/// Returns the first mode's place in the full spectrum when the count could be taken.
///
/// The count resolves eigenvalues only to the factorization's backward error, about
/// ε‖K‖/‖M‖ ≈ ε λ_max absolute: below that distance (the lowest modes of a very fine mesh,
/// whose λ₁/λ_max is ~ε) σ cannot be placed between eigenvalues and the check is skipped, as
/// it is when the unpivoted factorization grows. O(n) band factorizations, two of them.
fn sturm_check(s: &Structure, modes: &Modes, shifted: bool) -> Result<Option<usize>, Error> {
    use crate::assembly::band::sturm_count;
    let w2: Vec<f64> = modes.omega_rad_s.iter().map(|w| w * w).collect();
    let (Some(&lo), Some(&hi)) = (w2.first(), w2.last()) else {
        return Ok(Some(0));
    };
    let (kb, mb) = (s.stiffness_band(), s.mass_band());
    // The factorization's eigenvalue resolution, ~ε λ_max of the wing: λ_max from Irons' element
    // bound (λ_max of the assembled pencil ≤ the largest element λ_max(K_e, M_e); the penalty
    // clamp's springs are left out — its artificial root modes lie far above the wing's — and the
    // CG coupling too): the LDLᵀ's backward error moves a smooth low mode's λ by ~ε·λ_max (its
    // rows cancel on smooth vectors), taken with a margin of 100.
    let resolution = 100.0 * f64::EPSILON * element_lambda_max(s);
    // Below each eigenvalue by more than its own round-off: the reduction by the flexibility
    // gets μ = 1/ω² to ε·μ_max absolute, so λ to ε·λ²/λ₁ (the highest modes of a full solve are
    // the least accurate), with the same margin of 10³.
    let place = |x: f64| {
        let gap = (STURM_MARGIN * x)
            .max(resolution)
            .max(1e3 * f64::EPSILON * x * (x / modes.reference_omega2));
        (gap < 0.5 * x).then_some(x - gap)
    };
    let (Some(s_lo), Some(s_hi)) = (place(lo), place(hi)) else {
        return Ok(None);
    };
    let (Some(n_lo), Some(n_hi)) = (sturm_count(kb, mb, s_lo), sturm_count(kb, mb, s_hi)) else {
        return Ok(None);
    };
    let between = |x: f64| x >= s_lo && x < s_hi;
    let dropped = |pred: &dyn Fn(f64) -> bool| {
        modes
            .dropped
            .iter()
            .filter(|d| pred(d.omega_rad_s.powi(2)))
            .count()
    };
    let expected = w2.iter().filter(|x| between(**x)).count() + dropped(&between);
    let f = |x: f64| x.sqrt() / (2.0 * std::f64::consts::PI);
    if n_hi.saturating_sub(n_lo) != expected {
        return Err(Error::non_finite(
            "modal analysis",
            format!(
                "the Sturm count finds {} eigenvalues from {:.6} to {:.6} Hz, the solver returned {expected}: {}",
                n_hi.saturating_sub(n_lo),
                f(lo),
                f(hi),
                if n_hi.saturating_sub(n_lo) > expected {
                    "a mode was missed"
                } else {
                    "a mode was returned twice or is spurious"
                }
            ),
        ));
    }
    let dropped_below = dropped(&|x| x < s_lo);
    if !shifted && n_lo > dropped_below {
        return Err(Error::non_finite(
            "modal analysis",
            format!(
                "the Sturm count finds {} eigenvalue(s) below the lowest mode returned ({:.6} Hz): a mode was missed",
                n_lo - dropped_below,
                f(lo)
            ),
        ));
    }
    Ok(Some(n_lo))
}

/// The dense path: (ω², shapes) of the lowest `count` wing modes.
///
/// With M = L Lᵀ (Cholesky) and the exact flexibility F = K⁻¹ ([`crate::assembly::Flexibility`]),
/// K φ = ω² M φ becomes the standard problem C y = μ y, C = Lᵀ F L, μ = 1/ω², φ = L⁻ᵀ y. The
/// lowest modes are the largest μ and come out to ~ε relative at any mesh size — neither
/// reduction by M of K (which loses ε·cond(K) on ω₁: 0.1 % at 3000 DoFs, measured) nor the
/// Cholesky of K (backward error ε‖K‖, fatal at 10⁶ elements) is involved.
fn dense_pairs(
    s: &Structure,
    count: usize,
    filter: &mut PenaltyFilter,
) -> Result<(Vec<f64>, Mat<f64>), Error> {
    let n = s.len();
    // Only the candidates we may report: the lowest count + (penalized DoFs) modes.
    let pen = s.dofs.penalized();
    let ncand = (count + pen.len()).min(n);
    let (mu, y) = reduced_flexibility_eigen(s, ncand)?;
    let m = s.mass();
    let my = m * &y;
    let kp = s.root_spring().unwrap_or(0.0);
    let mut cols = Vec::with_capacity(count);
    for col in 0..ncand {
        if cols.len() == count {
            break;
        }
        let omega2 = 1.0 / mu[col];
        if !pen.is_empty() {
            let phi = y.col(col);
            let t: f64 = phi.transpose() * my.col(col);
            let t_pen: f64 = pen.iter().map(|&i| phi[i] * my[(i, col)]).sum();
            // Strain energy φᵀKφ = ω² φᵀMφ; the penalty springs' share k_p Σ φ_i².
            let u_pen: f64 = pen.iter().map(|&i| kp * phi[i] * phi[i]).sum();
            if !filter.keep(omega2, t_pen / t, u_pen / (omega2 * t)) {
                continue; // an artificial mode of the penalty clamp
            }
        }
        cols.push((omega2, col));
    }
    cols.sort_by(|a, b| a.0.total_cmp(&b.0));
    let kept = cols.len();
    let phi = Mat::from_fn(n, kept, |i, j| y[(i, cols[j].1)]);
    let omega2 = cols.iter().map(|c| c.0).collect();
    Ok((omega2, phi))
}

/// Every eigenpair of the structure, ascending, with no artificial penalty-clamp mode removed: the
/// complete modal basis x = Φη of the physical coordinates (Φᵀ M Φ = I, Φ square), which the exact
/// mode-by-mode time discretization needs. Dense path (same reduction as [`solve`]'s).
pub fn all_modes(s: &Structure) -> Result<Modes, Error> {
    s.check_dense("the complete modal basis")?;
    let n = s.len();
    // `finish` takes the better Rayleigh quotient per mode and restores ascending order where the
    // highest modes' μ (round-off) misplaced them.
    let (omega2, phi, lref) = match soft_root::pairs(s, n)? {
        Some(d) => (d.omega2, d.phi, d.lambda_ref),
        None => {
            let (mu, phi) = reduced_flexibility_eigen(s, n)?;
            (
                mu.iter().map(|m| 1.0 / m).collect::<Vec<_>>(),
                phi,
                1.0 / mu[0],
            )
        }
    };
    let mut modes = finish(s, omega2, phi, vec![f64::NAN; n], lref);
    check_spectrum(&modes)?;
    accuracy::check_residuals(s, &mut modes, SolverPath::Dense)?;
    modes.accuracy = accuracy::estimate(s, &modes);
    Ok(modes)
}

/// Frequencies and shapes must be finite, and the frequencies ascending (to round-off): an extreme
/// case (stiffnesses or masses near the ends of the double range) that breaks either is a failed
/// analysis, never a mode table.
fn check_spectrum(modes: &Modes) -> Result<(), Error> {
    let w = &modes.omega_rad_s;
    if let Some(i) = w.iter().position(|v| !v.is_finite()) {
        return Err(Error::non_finite(
            "modal analysis",
            format!(
                "ω of mode {} is {} (hint: check the case's stiffnesses and masses)",
                i + 1,
                w[i]
            ),
        ));
    }
    if let Some(i) = (1..w.len()).find(|&i| w[i] < w[i - 1] * (1.0 - 1e-9)) {
        return Err(Error::non_finite(
            "modal analysis",
            format!(
                "frequencies not ascending: ω{} = {} < ω{} = {} rad/s (round-off beyond the solver's accuracy)",
                i + 1,
                w[i],
                i,
                w[i - 1]
            ),
        ));
    }
    // The backward error of every pair is finite unless K or M holds a non-finite entry (a
    // stiffness such as EI = 1e308 overflows in assembly): the pairs are then meaningless.
    if let Some(i) = modes.residuals.iter().position(|r| !r.is_finite()) {
        return Err(Error::non_finite(
            "modal analysis",
            format!(
                "the residual of mode {} is {}: the assembled stiffness or mass is not finite (hint: check the case's stiffnesses and masses)",
                i + 1,
                modes.residuals[i]
            ),
        ));
    }
    let phi = modes.shapes();
    for j in 0..phi.ncols() {
        if (0..phi.nrows()).any(|i| !phi[(i, j)].is_finite()) {
            return Err(Error::non_finite(
                "modal analysis",
                format!("the shape of mode {} is not finite", j + 1),
            ));
        }
    }
    Ok(())
}

/// The `count` largest eigenpairs (μ descending: the lowest modes first; φ = L⁻ᵀy) of
/// Lᵀ F L y = μ y, M = L Lᵀ, F = K⁻¹ by statics. See [`dense_pairs`] for why this reduction.
fn reduced_flexibility_eigen(s: &Structure, count: usize) -> Result<(Vec<f64>, Mat<f64>), Error> {
    let n = s.len();
    let llt = s
        .mass()
        .llt(Side::Lower)
        .map_err(|_| Error::NotPositiveDefinite {
            matrix: "mass",
            free_dofs: n,
        })?;
    let l = llt.L();
    let mut fl = l.to_owned();
    s.flexibility().solve_in_place(fl.as_mut());
    let c = l.transpose() * &fl;
    let c = Mat::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| Error::NoConvergence {
            what: "symmetric eigensolver".into(),
        })?;
    // μ ascending → ω descending: walk from the end.
    let mut y = Mat::from_fn(n, count, |i, col| evd.U()[(i, n - 1 - col)]);
    l.transpose().solve_upper_triangular_in_place(y.as_mut());
    let mu = (0..count).map(|col| evd.S()[n - 1 - col]).collect();
    Ok((mu, y))
}

/// Shared post-processing of both paths: mass orthonormalisation, sign rule, energy fractions,
/// labels, names and residuals. `omega2` are the solver's eigenvalues (ascending), `lambda_ref`
/// the lowest eigenvalue of the operator that gave them (ω₁², see [`soft_root`] otherwise).
fn finish(
    s: &Structure,
    omega2: Vec<f64>,
    mut phi: Mat<f64>,
    inverse_residuals: Vec<f64>,
    lambda_ref: f64,
) -> Modes {
    let n = s.len();
    let kept = phi.ncols();
    let (msp, ksp) = (s.mass_band(), s.stiffness_band());
    // Mass orthonormalisation in frequency order (Cholesky–QR, equivalent to Gram–Schmidt in
    // the M inner product), where the solver left more than round-off (the dense reduction
    // leaves high modes orthogonal only to ~ε·cond).
    let mut mphi = msp.mul(phi.as_ref());
    let g = phi.transpose() * &mphi;
    let off = (0..kept)
        .flat_map(|i| (0..kept).map(move |j| (i, j)))
        .map(|(i, j)| (g[(i, j)] - if i == j { 1.0 } else { 0.0 }).abs())
        .fold(0.0, f64::max);
    if off > 1e-13 {
        let g = Mat::from_fn(kept, kept, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
        if let Ok(lg) = g.llt(Side::Lower) {
            let mut phit = phi.transpose().to_owned();
            lg.L().solve_lower_triangular_in_place(phit.as_mut());
            phi = phit.transpose().to_owned();
            mphi = msp.mul(phi.as_ref());
        }
    }
    let mdiag = msp.diagonal();
    // Sign rule: the component of largest |√Mᵢᵢ φᵢ| is positive.
    for j in 0..kept {
        let pivot = (0..n)
            .max_by(|&a, &b| {
                (phi[(a, j)].abs() * mdiag[a].sqrt())
                    .total_cmp(&(phi[(b, j)].abs() * mdiag[b].sqrt()))
            })
            .unwrap_or(0);
        if phi[(pivot, j)] < 0.0 {
            phi.col_mut(j).iter_mut().for_each(|v| *v = -*v);
            mphi.col_mut(j).iter_mut().for_each(|v| *v = -*v);
        }
    }
    let knorm = ksp.abs_row_sums().into_iter().fold(0.0, f64::max);
    let lmax = accuracy::lambda_max_bound(s);
    let is_t: Vec<bool> = (0..n).map(|i| s.dofs.dof_of(i).1 == Dof::Phi).collect();
    let mut omega = Vec::with_capacity(kept);
    let (mut bf, mut tf, mut labels, mut residuals) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // One mode at a time, so a 10⁶-element model holds only Φ and MΦ in full.
    for j in 0..kept {
        let phi_j = phi.subcols(j, 1);
        let kphi = ksp.mul(phi_j);
        // Two Rayleigh quotients: with K (error ~ε·λ_max/ω², good for high modes) and with the
        // inverse operator (error ~ε·ω²/ω₁², good for low modes: the solver's value). Each mode
        // takes the one with the smaller round-off.
        let rq_k: f64 = phi.col(j).transpose() * kphi.col(0);
        let omega2_j = if rq_k * rq_k > lambda_ref * lmax {
            rq_k
        } else {
            omega2[j]
        };
        // Family energies: φ_bᵀ M_bb φ_b and φ_tᵀ M_tt φ_t (the cross terms of an offset excluded).
        let phi_b = Mat::from_fn(n, 1, |i, _| if is_t[i] { 0.0 } else { phi[(i, j)] });
        let mb = msp.mul(phi_b.as_ref());
        let tb: f64 = phi_b.col(0).transpose() * mb.col(0);
        let tt: f64 = (0..n)
            .filter(|&i| is_t[i])
            .map(|i| phi[(i, j)] * (mphi[(i, j)] - mb[(i, 0)]))
            .sum();
        let b = tb / (tb + tt);
        bf.push(b);
        tf.push(1.0 - b);
        labels.push(if b >= LABEL_THRESHOLD {
            ModeLabel::Bending
        } else if 1.0 - b >= LABEL_THRESHOLD {
            ModeLabel::Torsion
        } else {
            ModeLabel::Coupled
        });
        let r = (0..n)
            .map(|i| (kphi[(i, 0)] - omega2_j * mphi[(i, j)]).powi(2))
            .sum::<f64>()
            .sqrt();
        residuals.push(r / (knorm * phi.col(j).norm_l2()));
        omega.push(omega2_j.max(0.0).sqrt());
    }
    // The solver's order is by its own eigenvalue; where the K Rayleigh quotient replaced it (the
    // highest modes of a fine mesh or a penalty clamp) two neighbours can swap by round-off:
    // restore ascending ω, moving every per-mode quantity with its mode.
    if omega.windows(2).any(|w| w[1] < w[0]) {
        let mut order: Vec<usize> = (0..kept).collect();
        order.sort_by(|&a, &b| omega[a].total_cmp(&omega[b]));
        let take = |v: &[f64]| -> Vec<f64> { order.iter().map(|&k| v[k]).collect() };
        omega = take(&omega);
        bf = take(&bf);
        tf = take(&tf);
        residuals = take(&residuals);
        let inv = take(&inverse_residuals);
        labels = order.iter().map(|&k| labels[k]).collect();
        phi = Mat::from_fn(n, kept, |i, j| phi[(i, order[j])]);
        return finish_named(phi, omega, bf, tf, labels, residuals, inv, lambda_ref);
    }
    finish_named(
        phi,
        omega,
        bf,
        tf,
        labels,
        residuals,
        inverse_residuals,
        lambda_ref,
    )
}

/// The [`Modes`] of `finish`, named by family in frequency order.
#[allow(clippy::too_many_arguments)]
fn finish_named(
    phi: Mat<f64>,
    omega: Vec<f64>,
    bf: Vec<f64>,
    tf: Vec<f64>,
    labels: Vec<ModeLabel>,
    residuals: Vec<f64>,
    inverse_residuals: Vec<f64>,
    reference_omega2: f64,
) -> Modes {
    let names = family_names(&bf);
    Modes {
        first_index: Some(0),
        omega_rad_s: omega,
        shapes: phi,
        bending_fraction: bf,
        torsion_fraction: tf,
        labels,
        names,
        residuals,
        inverse_residuals,
        solver: SolverPath::Dense,
        accuracy: Vec::new(),
        dropped: Vec::new(),
        warnings: Vec::new(),
        reference_omega2,
    }
}

/// Names by dominant family (more than half the kinetic energy), numbered in frequency order:
/// a coupled mode that is mostly torsion is `nT`.
fn family_names(bending_fraction: &[f64]) -> Vec<String> {
    let (mut nb, mut nt) = (0, 0);
    bending_fraction
        .iter()
        .map(|&b| {
            if b >= 0.5 {
                nb += 1;
                format!("{nb}B")
            } else {
                nt += 1;
                format!("{nt}T")
            }
        })
        .collect()
}

#[cfg(test)]
mod penalty_filter_tests {
    use super::*;

    /// The old filter dropped any mode with more than half its kinetic energy on the root: a
    /// pitch mode of a short wing swinging a heavy root mass (r = 0.6) whose strain is in the
    /// wing (s = 0.05) was lost. Now it is kept, with a doubtful-classification warning.
    #[test]
    fn heavy_root_wing_mode_is_kept_and_warned() {
        assert_eq!(classify_root_mode(0.6, 0.05), (false, true));
        assert_eq!(classify_root_mode(1.0, 1.0), (true, false));
        assert_eq!(classify_root_mode(1e-9, 1e-9), (false, false));
        assert_eq!(classify_root_mode(0.7, 0.8), (true, true));
        let mut f = PenaltyFilter::default();
        assert!(f.keep(100.0, 0.6, 0.05));
        assert!(!f.keep(1e12, 1.0, 1.0));
        let w = f.warnings(10.0);
        assert!(
            w.iter()
                .any(|w| w.contains("1 artificial root mode(s) dropped"))
        );
        assert!(w.iter().any(|w| w.contains("kept as a wing mode")));
    }
}

#[cfg(test)]
mod sturm_tests;
