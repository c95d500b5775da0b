//! Flutter and divergence of a case, one call: p-k, k or the state-space plant's poles over a
//! speed sweep at one density ([`flutter`]), or the flutter boundary over densities/altitudes
//! ([`flutter_boundary`]). [`FlutterAnalysis`] is the prepared form (modes, aerodynamic operator,
//! modal damping and the divergence operator built once) for callers that run many densities.
//!
//! The aerodynamics enter only through [`AeroOperator`]: strip theory today
//! ([`crate::aero::AeroModel`]); a new theory is a new operator, the solvers are unchanged.

use std::sync::Arc;

use faer::{Mat, c64};
use serde::ser::{Serialize, SerializeMap, Serializer};

use super::{Air, FLUTTER_TOLERANCE_M_S, mode_count};
use crate::aero::dlm::DlmOperator;
use crate::aero::flap_dof::FlapDofs;
use crate::aero::{
    AeroModel, AeroOperator, Divergence, FlutterBasis, FlutterPoint, FlutterProblem, FlutterSweep,
    Theory,
};
use crate::assembly::{Structure, assemble};
use crate::damping::{damping_matrix, damping_operator};
use crate::error::{Error, InputError};
use crate::modal::{self, Modes};
use crate::model::{AeroTheory, Model};

/// The flutter solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlutterMethod {
    /// p-k (Hassig): iterated reduced frequency per branch, true damping.
    #[default]
    Pk,
    /// k (V-g): the structural damping harmonic motion needs at each reduced frequency.
    K,
    /// The eigenvalues of the time-domain aeroservoelastic plant across speed (Jones lags with
    /// strip theory, Roger's fit of the table with the doublet lattice).
    Statespace,
}

impl FlutterMethod {
    /// `pk`, `k`, `statespace` (the JSON `method`).
    pub fn name(self) -> &'static str {
        match self {
            FlutterMethod::Pk => "pk",
            FlutterMethod::K => "k",
            FlutterMethod::Statespace => "statespace",
        }
    }
}

/// What a flutter analysis runs; `Default` is the documented default of every field.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct FlutterOptions {
    /// The solver [default: p-k].
    pub method: FlutterMethod,
    /// The strip-theory model [default: unsteady Theodorsen].
    pub theory: Theory,
    /// Modes of the modal basis [default: [`super::DEFAULT_MODES`], or all when fewer].
    pub modes: Option<usize>,
    /// Speeds of the sweep (m/s, ascending) [default: the case's `aero.speed_min/max/count`].
    pub speeds_m_s: Option<Vec<f64>>,
    /// Air density [default: the case's `[aero]`, else sea level].
    pub air: Option<Air>,
    /// Speed tolerance of the refined crossings (m/s) [default: [`FLUTTER_TOLERANCE_M_S`]].
    pub tolerance_m_s: f64,
    /// Also the divergence speed [default: true].
    pub divergence: bool,
    /// The aerodynamic theory [default: the case's `aero.theory`, strip when absent].
    pub aero_theory: Option<AeroTheory>,
    /// State-space method: the rational-function fit of the aerodynamics [default: Roger's
    /// with the doublet lattice; none (Jones' lags) with strip theory, where either fit of the
    /// unsteady strip operator may be asked for].
    pub rfa: Option<super::plant::RfaMethod>,
    /// Lag roots of the fit [default: [`super::plant::ROGER_DEFAULT_LAGS`]].
    pub lags: Option<Vec<f64>>,
    /// Highest reduced frequency of the fit [default: 2, or the doublet-lattice table's end].
    pub k_max: Option<f64>,
}

impl Default for FlutterOptions {
    fn default() -> Self {
        FlutterOptions {
            method: FlutterMethod::Pk,
            theory: Theory::Unsteady,
            modes: None,
            speeds_m_s: None,
            air: None,
            tolerance_m_s: FLUTTER_TOLERANCE_M_S,
            divergence: true,
            aero_theory: None,
            rfa: None,
            lags: None,
            k_max: None,
        }
    }
}

/// The flutter and divergence result at one density.
#[derive(Debug, Clone)]
pub struct FlutterResult {
    pub method: FlutterMethod,
    pub density_kg_m3: f64,
    /// The ISA altitude the density came from, when it did (boundary over altitudes).
    pub altitude_m: Option<f64>,
    /// Branches, refined flutter points and findings over the sweep's speeds.
    pub sweep: FlutterSweep,
    /// Static divergence speed (m/s); `None` when there is none (or it was not asked for).
    pub divergence_m_s: Option<f64>,
    /// The plant's poles at each speed (state-space method only).
    pub poles: Option<Vec<Vec<c64>>>,
    /// Everything the user must see: the modal basis's warnings, then the sweep's.
    pub warnings: Vec<String>,
    /// How the divergence speed was found when it is not strip theory's physical-coordinate
    /// solver: the doublet lattice's steady stiffness in the modal basis (JSON
    /// `divergence_basis`, absent for strip theory).
    pub divergence_basis: Option<String>,
    /// Roger's fit of the plant when it approximates a tabulated operator (state-space method
    /// with the doublet lattice; JSON `roger_fit`, absent otherwise).
    pub roger_fit: Option<super::plant::RogerFitSummary>,
    /// The rational-function fit of the state-space plant, either method (JSON `rfa`: method,
    /// lag states, error, iterations, converged; absent for Jones' lags and the other methods).
    pub rfa: Option<super::plant::RfaSummary>,
    /// The doublet lattice's k table: automatic or the case's, its size, reach and midpoint
    /// accuracy (JSON `dlm_table`, absent for strip theory).
    pub dlm_table: Option<crate::aero::dlm::TableReport>,
}

/// `method`, `density_kg_m3`, `flutter` (points), `divergence` ({`speed_m_s`} or null),
/// `status`, `stable_everywhere`, `findings`, `warnings`, `branches`: the JSON of
/// `flexwing flutter --json`.
impl Serialize for FlutterResult {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("method", self.method.name())?;
        m.serialize_entry("density_kg_m3", &self.density_kg_m3)?;
        m.serialize_entry("flutter", &self.sweep.points)?;
        m.serialize_entry("divergence", &self.divergence())?;
        if let Some(b) = &self.divergence_basis {
            m.serialize_entry("divergence_basis", b)?;
        }
        if let Some(f) = &self.roger_fit {
            m.serialize_entry("roger_fit", f)?;
        }
        if let Some(f) = &self.rfa {
            m.serialize_entry("rfa", f)?;
        }
        if let Some(t) = &self.dlm_table {
            m.serialize_entry("dlm_table", t)?;
        }
        m.serialize_entry("status", self.sweep.status())?;
        m.serialize_entry("stable_everywhere", &self.sweep.stable_everywhere())?;
        m.serialize_entry("findings", &self.sweep.findings)?;
        m.serialize_entry("warnings", &self.warnings)?;
        let branches: Vec<BranchJson<'_>> = self
            .sweep
            .branches
            .iter()
            .map(|b| BranchJson(b, self.method))
            .collect();
        m.serialize_entry("branches", &branches)?;
        m.end()
    }
}

/// NASTRAN's damping g of a root from the damping ratio ζ (ζ > 0 stable): **positive g =
/// unstable**. For p-k and the state-space plant g = 2 Re p / Im p, NASTRAN's PK definition
/// (p = ω(γ + i), g = 2γ; MSC Nastran Aeroelastic Analysis User's Guide, PK method), which with
/// ζ = −Re p / |p| is g = −2ζ / √(1 − ζ²) ≈ −2ζ for light damping; `None` for a real
/// (non-oscillatory) root, |ζ| ≥ 1, which has no g. For the k method the branch's ζ is −g/2 of
/// the V-g problem's required structural damping, so g = −2ζ exactly.
pub fn nastran_g(method: FlutterMethod, zeta: f64) -> Option<f64> {
    match method {
        FlutterMethod::K => Some(-2.0 * zeta),
        FlutterMethod::Pk | FlutterMethod::Statespace => {
            (zeta.abs() < 1.0).then(|| -2.0 * zeta / (1.0 - zeta * zeta).sqrt())
        }
    }
}

/// A branch in `flutter --json`: the fields of [`Branch`]'s JSON (`damping` = ζ, kept for the
/// scripts that read it) plus `zeta` (the same ζ, named) and `g` ([`nastran_g`], null for a
/// real root).
pub(super) struct BranchJson<'a>(pub(super) &'a crate::aero::Branch, pub(super) FlutterMethod);

impl Serialize for BranchJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (b, method) = (self.0, self.1);
        let mut m = s.serialize_map(Some(8))?;
        m.serialize_entry("branch", &(b.mode + 1))?;
        m.serialize_entry("label", &b.label)?;
        m.serialize_entry("speed_m_s", &b.speed_m_s)?;
        m.serialize_entry("omega_rad_s", &b.omega_rad_s)?;
        m.serialize_entry("damping", &b.damping)?;
        m.serialize_entry("zeta", &b.damping)?;
        let g: Vec<Option<f64>> = b.damping.iter().map(|&z| nastran_g(method, z)).collect();
        m.serialize_entry("g", &g)?;
        m.serialize_entry("k", &b.k)?;
        m.end()
    }
}

/// The divergence speed as JSON: `{"speed_m_s": U}`.
#[derive(serde::Serialize)]
pub struct DivergencePoint {
    pub speed_m_s: f64,
}

impl FlutterResult {
    fn divergence(&self) -> Option<DivergencePoint> {
        self.divergence_m_s
            .map(|speed_m_s| DivergencePoint { speed_m_s })
    }
    /// The first flutter point when the sweep's status is `flutter` (the boundary's flutter
    /// speed); `None` for every other status.
    pub fn flutter_onset(&self) -> Option<&FlutterPoint> {
        self.sweep
            .points
            .first()
            .filter(|_| self.sweep.status() == "flutter")
    }
}

/// The flutter boundary: one [`FlutterResult`] per density (or altitude), in the given order.
#[derive(Debug, Clone)]
pub struct FlutterBoundary {
    pub method: FlutterMethod,
    pub conditions: Vec<FlutterResult>,
}

/// `method` and `sweep`: per condition `density_kg_m3`, `altitude_m`, `flutter`, `divergence`,
/// `status`, `findings`, `warnings` (the branches are left out: one diagram per density).
impl Serialize for FlutterBoundary {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        struct Row<'a>(&'a FlutterResult);
        impl Serialize for Row<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let r = self.0;
                let mut m = s.serialize_map(None)?;
                m.serialize_entry("density_kg_m3", &r.density_kg_m3)?;
                m.serialize_entry("altitude_m", &r.altitude_m)?;
                m.serialize_entry("flutter", &r.sweep.points)?;
                m.serialize_entry("divergence", &r.divergence())?;
                m.serialize_entry("status", r.sweep.status())?;
                m.serialize_entry("findings", &r.sweep.findings)?;
                m.serialize_entry("warnings", &r.sweep.warnings())?;
                m.end()
            }
        }
        let mut m = s.serialize_map(Some(2))?;
        m.serialize_entry("method", self.method.name())?;
        let rows: Vec<Row<'_>> = self.conditions.iter().map(Row).collect();
        m.serialize_entry("sweep", &rows)?;
        m.end()
    }
}

/// A flutter analysis prepared once for any number of densities: the modal basis, the
/// aerodynamic operator in it, the modal structural damping and the divergence operator.
pub struct FlutterAnalysis {
    options: FlutterOptions,
    model: Model,
    structure: Structure,
    modes: Arc<Modes>,
    /// The basis of p-k and k: the modes, or the coupled wing–flap modes when flaps on hinge
    /// springs are degrees of freedom ([`FlapDofs`]); with its viscous damping.
    basis: Arc<FlutterBasis>,
    basis_damping: Mat<f64>,
    aero: Arc<dyn AeroOperator>,
    /// Modal viscous damping Φᵀ C Φ and the hysteretic g.
    modal_damping: (Mat<f64>, f64),
    /// The physical viscous C (state-space method only: the plant is built from it).
    viscous: Option<Mat<f64>>,
    divergence: Option<DivergenceSolver>,
    /// With flap DoFs under strip theory: the held-flap divergence speeds (m/s) at ρ = 1 kg/m³,
    /// exact (physical coordinates) and in the r modes; their ratio is the coupled (modal)
    /// value's truncation check at every density.
    held_divergence_at_unit_density: Option<(Option<f64>, Option<f64>)>,
    /// Roger's fit of the doublet-lattice table (state-space method with theory = "dlm").
    roger: Option<(crate::aero::rfa::RogerFit, super::plant::RogerFitSummary)>,
    /// Karpel's minimum-state fit instead (state-space method with `rfa` karpel).
    karpel: Option<crate::aero::rfa_ms::MinimumStateFit>,
    /// The fit's summary, either method.
    rfa: Option<super::plant::RfaSummary>,
    speeds_m_s: Vec<f64>,
    warnings: Vec<String>,
    /// The Mach number the aerodynamics use: the case's for the doublet lattice, 0 for strip
    /// theory (incompressible).
    mach: f64,
    /// The doublet lattice's largest box chord and span (m) and its panel counts: flutter
    /// points at a k the lattice does not resolve are flagged
    /// ([`FlutterSweep::flag_unresolved_by_lattice`]).
    lattice: Option<crate::aero::flutter::LatticeBoxes>,
    /// The doublet lattice's k table, for the result.
    dlm_table: Option<crate::aero::dlm::TableReport>,
}

impl FlutterAnalysis {
    /// Checks the options against the model and builds what every density shares. Input
    /// errors name the option field (`modes`, `speeds_m_s`, `segment.chord` for a case without
    /// aerodynamic data, `damping.kind` for a damping the method cannot take).
    pub fn new(model: &Model, options: &FlutterOptions) -> Result<FlutterAnalysis, Error> {
        if model.segments.iter().all(|s| s.aero.is_none()) {
            return Err(InputError::new(
                "segment.chord",
                format!("'{}' has no aerodynamic data", model.title),
            )
            .hint("give chord and elastic_axis on the segments, e.g. examples/goland_wing.toml")
            .into());
        }
        let flight = model.flight.unwrap_or_default();
        let speeds_m_s = match &options.speeds_m_s {
            Some(v) => check_speeds(v)?,
            // Validated by the model builder (aero.speed_min/max/count).
            None => flight.speeds_m_s(),
        };
        if !(options.tolerance_m_s > 0.0 && options.tolerance_m_s.is_finite()) {
            return Err(InputError::new(
                "tolerance_m_s",
                format!("must be > 0 m/s, got {}", options.tolerance_m_s),
            )
            .into());
        }
        let structure = assemble(model);
        let n = mode_count(options.modes, &structure)?;
        let modes = modal::solve(&structure, Some(n))?;
        let mut warnings = modes.warnings.clone();
        let theory = options.aero_theory.unwrap_or(model.aero_theory);
        // A flap on a hinge spring is a degree of freedom (β with its inertia, spring and
        // aerodynamic hinge moment): in Theodorsen's strip theory Jones' plant carries it in the
        // state-space method, the coupled wing–flap basis (aero/flap_dof.rs) in p-k, k and
        // divergence; the doublet lattice's flap columns and hinge-moment rows carry it in the
        // same basis for p-k, k and divergence. The quasi-steady/steady strip models and the
        // rational-function fits (`rfa` of the strip operator, the lattice's plant: modal plants
        // without flap states) hold the flap at zero (an irreversible servo): aileron flutter
        // would be missed, so say so.
        let carries_flap_dof = match (theory, options.method) {
            (AeroTheory::Strip, FlutterMethod::Statespace) => options.rfa.is_none(),
            (AeroTheory::Strip, _) => options.theory == Theory::Unsteady,
            (AeroTheory::Dlm, method) => method != FlutterMethod::Statespace,
        };
        if !carries_flap_dof {
            for (i, f) in model.flaps.iter().enumerate() {
                if f.hinge_stiffness_n_m_rad.is_some() {
                    warnings.push(format!(
                        "flap {} has a hinge_stiffness, but this flutter method holds it at zero (an irreversible servo): its own degree of freedom and any flap-coupled (aileron) flutter are not in this result; strip theory's unsteady model carries it (p-k, k, statespace with Jones' lags), the doublet lattice in p-k and k",
                        i + 1
                    ));
                }
            }
        }
        if theory == AeroTheory::Dlm && options.theory != Theory::Unsteady {
            return Err(InputError::new(
                "theory",
                format!(
                    "the strip-theory model \"{}\" does not apply to the doublet lattice",
                    options.theory.name()
                ),
            )
            .hint("leave the strip-theory model at its default (unsteady) with theory = \"dlm\"")
            .into());
        }
        // Modal damping from the structured C (band parts and low-rank modal terms), O(n) for
        // any mesh; the same Φᵀ C Φ as the dense C gives, to round-off.
        let modal_damping = damping_operator(&structure, &model.damping)?.modal(modes.shapes());
        // The k the sweep reaches: the top frequency of the basis (modes and hinge-spring
        // flaps) at the lowest speed, with the k method's margin 1.5.
        let omega_top = modes
            .omega_rad_s
            .iter()
            .copied()
            .chain(
                crate::aero::ase::flap_branch_starts(model)
                    .iter()
                    .map(|f| f.omega_rad_s),
            )
            .fold(0.0, f64::max);
        let b_ref = model
            .segments
            .iter()
            .find_map(|g| g.aero)
            .map_or(1.0, |a| a.semichord_m());
        let k_needed = 1.5 * omega_top * b_ref / speeds_m_s[0];
        // p-k and k evaluate the table at every k their roots reach; the state-space plant fits
        // it up to its k_max only (the default list), so it needs no covering table.
        let k_needed = (options.method != FlutterMethod::Statespace).then_some(k_needed);
        let mut dlm = match theory {
            AeroTheory::Dlm => Some(DlmOperator::covering(
                model,
                &structure,
                modes.shapes(),
                &model.dlm,
                flight.mach,
                k_needed,
            )?),
            AeroTheory::Strip => None,
        };
        let dlm_table = dlm.as_ref().map(|d| d.table_report.clone());
        warnings.extend(dlm.iter().flat_map(|d| d.warnings()));
        // The coupled basis takes the lattice over when it is built (it reads the flap rows and
        // columns of the same table).
        let flap_dofs = if carries_flap_dof {
            FlapDofs::new(model, &structure, &modes, &modal_damping.0, &mut dlm)?
        } else {
            None
        };
        let (aero, basis, basis_damping): (Arc<dyn AeroOperator>, _, _) = match (flap_dofs, dlm) {
            (Some(fd), _) => {
                let (basis, damping) = (fd.basis().clone(), fd.damping().clone());
                (Arc::new(fd), basis, damping)
            }
            (None, Some(op)) => (
                Arc::new(op),
                FlutterBasis::of_modes(&modes),
                modal_damping.0.clone(),
            ),
            (None, None) => (
                Arc::new(
                    AeroModel::new(model, &structure, modes.shapes(), options.theory)
                        .expect("checked above: aerodynamic segments"),
                ),
                FlutterBasis::of_modes(&modes),
                modal_damping.0.clone(),
            ),
        };
        let has_flap_dofs = basis.len() > modes.len();
        if theory == AeroTheory::Strip && flight.mach > 0.0 {
            warnings.push(format!(
                "strip theory is incompressible: the case's Mach number {} is not used",
                flight.mach
            ));
        }
        let viscous = if options.method == FlutterMethod::Statespace {
            let c = damping_matrix(&structure, &model.damping)?;
            Some(c.viscous("the state-space flutter method")?.clone())
        } else {
            None
        };
        // The doublet lattice's plant is a fit of its table (Roger's by default, the default
        // lags, the table's nodes up to k = 2 or its end): Jones' lags are strip theory's.
        let fits = super::flutter_fit::fit_for(options, theory, model, aero.as_ref())?;
        let (roger, karpel, rfa) = fits;
        if let Some(w) = rfa.as_ref().and_then(super::plant::RfaSummary::warning) {
            warnings.push(w);
        }
        let lattice = match theory {
            AeroTheory::Dlm => {
                let surface = crate::aero::dlm::Surface::new(model, &model.dlm)?;
                let largest = |size: &dyn Fn(&[[f64; 2]; 4]) -> f64| {
                    surface
                        .boxes
                        .iter()
                        .map(|b| size(&b.corners))
                        .fold(0.0, f64::max)
                };
                let chord = |c: &[[f64; 2]; 4]| (c[3][0] - c[0][0]).max(c[2][0] - c[1][0]);
                let span = |c: &[[f64; 2]; 4]| c[1][1] - c[0][1];
                let aspect = surface
                    .boxes
                    .iter()
                    .map(|b| span(&b.corners) / chord(&b.corners))
                    .fold((f64::INFINITY, 0.0f64), |(lo, hi), a| {
                        (lo.min(a), hi.max(a))
                    });
                let boxes = crate::aero::flutter::LatticeBoxes {
                    chord_m: largest(&chord),
                    chordwise_panels: model.dlm.chordwise_panels,
                    span_m: largest(&span),
                    spanwise_panels: model.dlm.spanwise_panels,
                    aspect_ratios: aspect,
                };
                warnings.extend(boxes.aspect_warning());
                Some(boxes)
            }
            AeroTheory::Strip => None,
        };
        let divergence = match (options.divergence, theory) {
            (false, _) => None,
            // With flap DoFs the static problem is the coupled one (the flap deflects under its
            // hinge moment): (Λ + ρU² Ψᵀ K̂ Ψ) ξ = 0 in the coupled basis.
            (true, _) if has_flap_dofs => Some(DivergenceSolver::Modal {
                stiffness: aero.static_stiffness_per_rho_u2(),
                omega_rad_s: basis.omega_rad_s.clone(),
            }),
            (true, AeroTheory::Strip) => {
                Divergence::new(model, &structure).map(|d| DivergenceSolver::Strip(Box::new(d)))
            }
            (true, AeroTheory::Dlm) => Some(DivergenceSolver::Modal {
                stiffness: aero.static_stiffness_per_rho_u2(),
                omega_rad_s: modes.omega_rad_s.clone(),
            }),
        };
        // Strip theory's held-flap divergence has an exact solver in physical coordinates; the
        // coupled one is modal. The held-flap speeds both ways measure the truncation the
        // coupled value carries (`at` warns when it is visible); U_D ∝ 1/√ρ, so they are solved
        // once, at ρ = 1 kg/m³.
        let held_divergence_at_unit_density = match (&divergence, theory) {
            (Some(_), AeroTheory::Strip) if has_flap_dofs => {
                match (
                    Divergence::new(model, &structure),
                    AeroModel::new(model, &structure, modes.shapes(), Theory::Unsteady),
                ) {
                    (Some(exact), Some(held)) => {
                        let modal = DivergenceSolver::Modal {
                            stiffness: held.static_stiffness_per_rho_u2(),
                            omega_rad_s: modes.omega_rad_s.clone(),
                        };
                        Some((exact.speed(1.0)?, modal.speed(1.0)?))
                    }
                    _ => None,
                }
            }
            _ => None,
        };
        Ok(FlutterAnalysis {
            options: options.clone(),
            model: model.clone(),
            structure,
            modes: Arc::new(modes),
            basis: Arc::new(basis),
            basis_damping,
            aero,
            modal_damping,
            viscous,
            divergence,
            held_divergence_at_unit_density,
            roger,
            karpel,
            rfa,
            speeds_m_s,
            warnings,
            mach: if theory == AeroTheory::Dlm {
                flight.mach
            } else {
                0.0
            },
            lattice,
            dlm_table,
        })
    }

    /// The doublet lattice's k table ([`crate::aero::dlm::TableReport`]), for theory = "dlm".
    pub fn dlm_table(&self) -> Option<&crate::aero::dlm::TableReport> {
        self.dlm_table.as_ref()
    }

    /// The Mach number of the aerodynamics (0 for strip theory, which is incompressible).
    pub fn mach(&self) -> f64 {
        self.mach
    }

    /// Whether the aerodynamics are the doublet lattice's (else strip theory's).
    pub fn is_dlm(&self) -> bool {
        self.aero.k_range().is_some()
    }

    pub fn options(&self) -> &FlutterOptions {
        &self.options
    }
    /// The structural modes the analysis was built from (the flap is held in them).
    pub fn modes(&self) -> &Modes {
        &self.modes
    }
    /// The basis the flutter problem is solved in: the structural modes, or — with hinge-spring
    /// flaps in p-k and k (strip theory or the doublet lattice) — the coupled modes of [η; β]
    /// (one more per flap).
    pub fn basis(&self) -> &FlutterBasis {
        &self.basis
    }
    /// The speeds of the sweep (m/s).
    pub fn speeds_m_s(&self) -> &[f64] {
        &self.speeds_m_s
    }
    /// The reference semichord of the reduced frequency (m).
    pub fn b_ref_m(&self) -> f64 {
        self.aero.b_ref_m()
    }
    /// The warnings of the shared parts (the modal basis, the flight condition).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// The modal flutter problem at density ρ.
    pub fn problem(&self, rho_kg_m3: f64) -> FlutterProblem {
        FlutterProblem {
            aero: Arc::clone(&self.aero),
            basis: Arc::clone(&self.basis),
            damping: self.basis_damping.clone(),
            g: self.modal_damping.1,
            rho: rho_kg_m3,
        }
    }

    /// Flutter and divergence at the options' density (`air`, else the case's).
    pub fn run(&self) -> Result<FlutterResult, Error> {
        let rho = super::density_kg_m3(self.options.air, &self.model)?;
        let altitude_m = match self.options.air {
            Some(Air::Altitude(h)) => Some(h),
            _ => None,
        };
        self.at(rho, altitude_m)
    }

    /// Flutter and divergence at density ρ (kg/m³); `altitude_m` is carried into the result.
    pub fn at(&self, rho_kg_m3: f64, altitude_m: Option<f64>) -> Result<FlutterResult, Error> {
        let rho = Air::Density(rho_kg_m3).density_kg_m3()?;
        let speeds = &self.speeds_m_s;
        let tol = self.options.tolerance_m_s;
        let (u_lo, u_hi) = (speeds[0], speeds[speeds.len() - 1]);
        let mut poles = None;
        let mut clipped: Option<String> = None;
        let mut sweep = match self.options.method {
            FlutterMethod::Pk => self.problem(rho).pk(speeds, tol)?,
            FlutterMethod::Statespace => {
                let c = self
                    .viscous
                    .as_ref()
                    .expect("built by new for the state-space method");
                let phi = self.modes.shapes();
                let s = match (&self.roger, &self.karpel) {
                    (_, Some(fit)) => {
                        let cs = phi.transpose() * c * phi;
                        crate::aero::ase::pole_sweep(
                            &|u, r| fit.plant(&self.modes, &cs, u, r, &[], &[])?.poles(),
                            &self.modes,
                            &[],
                            self.aero.b_ref_m(),
                            rho,
                            speeds,
                            tol,
                        )?
                    }
                    (Some((fit, _)), None) => {
                        let phi = self.modes.shapes();
                        let cs = phi.transpose() * c * phi;
                        crate::aero::ase::pole_sweep(
                            &|u, r| fit.plant(&self.modes, &cs, u, r, &[], &[])?.poles(),
                            &self.modes,
                            &[],
                            self.aero.b_ref_m(),
                            rho,
                            speeds,
                            tol,
                        )?
                    }
                    (None, None) => crate::aero::statespace_flutter(
                        &self.model,
                        &self.structure,
                        &self.modes,
                        c,
                        rho,
                        speeds,
                        tol,
                    )?,
                };
                let result = s.flutter();
                poles = Some(s.poles);
                result
            }
            FlutterMethod::K => {
                // The k range that covers the speed sweep for every mode of the basis: k = ω b/U
                // from the top mode at the lowest speed (×1.5) to the first at the highest (×½).
                let w = &self.basis.omega_rad_s;
                let b = self.aero.b_ref_m();
                let mut k_hi = 1.5 * w[w.len() - 1] * b / u_lo;
                let mut k_lo = 0.5 * w[0] * b / u_hi;
                // A tabulated operator (the doublet lattice) is swept inside its table only; the
                // speeds it leaves out are named in a warning.
                if let Some((t_lo, t_hi)) = self.aero.k_range() {
                    let (k0, k1) = (k_lo, k_hi);
                    k_hi = k_hi.min(t_hi);
                    k_lo = k_lo.max(t_lo).max(1e-6 * k_hi);
                    if k_hi < k1 || k_lo > k0 {
                        clipped = Some(format!(
                            "k method: the sweep's k range {k0:.4}..{k1:.4} is limited to \
                             {k_lo:.4}..{k_hi:.4} by aero.dlm.reduced_frequencies: the higher modes \
                             are not followed at the lowest speeds"
                        ));
                    }
                }
                self.problem(rho)
                    .k_method(k_hi, k_lo, speeds.len().max(200), tol)?
                    .within(u_lo, u_hi)
            }
        };
        // A point whose k the lattice does not resolve is flagged, not reported (the next
        // resolved point is the flutter result).
        if let Some(boxes) = &self.lattice {
            sweep.flag_unresolved_by_lattice(boxes, self.aero.b_ref_m(), self.mach);
        }
        let divergence_m_s = match &self.divergence {
            Some(d) => d.speed(rho)?,
            None => None,
        };
        let truncation = match (self.held_divergence_at_unit_density, divergence_m_s) {
            (Some((exact, modal)), Some(u_d)) if rho > 0.0 => {
                match (exact.map(|u| u / rho.sqrt()), modal.map(|u| u / rho.sqrt())) {
                    (Some(u_e), Some(u_m))
                        if (u_m / u_e - 1.0).abs() > DIVERGENCE_TRUNCATION_WARN =>
                    {
                        Some(format!(
                            "divergence at {u_d:.3} m/s is solved in the coupled basis of {} modes and the flap DoFs: with the flap held, that modal basis gives {u_m:.3} m/s against the exact {u_e:.3} m/s ({:+.2} %), a truncation error of that order in the coupled value; more modes (`modes`) reduce it",
                            self.modes.len(),
                            100.0 * (u_m / u_e - 1.0)
                        ))
                    }
                    (Some(u_e), None) => Some(format!(
                        "divergence at {u_d:.3} m/s is solved in the coupled basis of {} modes and the flap DoFs, but with the flap held that modal basis finds none where the exact solver finds {u_e:.3} m/s: the modal basis misses what carries divergence; more modes (`modes`) are needed",
                        self.modes.len()
                    )),
                    _ => None,
                }
            }
            _ => None,
        };
        let divergence_basis = match &self.divergence {
            Some(DivergenceSolver::Modal { omega_rad_s, .. }) => {
                let flaps = omega_rad_s.len().saturating_sub(self.modes.len());
                // Q_hh(0) is the lattice's notation; strip theory's steady stiffness is K̂.
                let q0 = if self.is_dlm() { "Q_hh(0)" } else { "K̂(0)" };
                Some(if flaps == 0 {
                    format!(
                        "{}: steady stiffness {q0} in the modal basis of {} modes",
                        self.aero.theory_name(),
                        omega_rad_s.len()
                    )
                } else {
                    format!(
                        "{}: steady stiffness {q0} in the coupled wing–flap basis of {} modes and {} flap DoFs (the flaps deflect under their hinge moments)",
                        self.aero.theory_name(),
                        self.modes.len(),
                        flaps
                    )
                })
            }
            _ => None,
        };
        let warnings = self
            .warnings
            .iter()
            .cloned()
            .chain(clipped)
            .chain(truncation)
            .chain(sweep.warnings())
            .collect();
        Ok(FlutterResult {
            method: self.options.method,
            density_kg_m3: rho,
            altitude_m,
            sweep,
            divergence_m_s,
            poles,
            warnings,
            divergence_basis,
            roger_fit: self.roger.as_ref().map(|r| r.1.clone()),
            rfa: self.rfa.clone(),
            dlm_table: self.dlm_table.clone(),
        })
    }

    /// The flutter boundary over `conditions`, in parallel (rayon); `done` is called after each
    /// condition (a progress bar). Stops between conditions when the current
    /// [`crate::cancel`] token is set ([`Error::Interrupted`]).
    pub fn boundary(
        &self,
        conditions: &[Air],
        done: &(dyn Fn() + Sync),
    ) -> Result<FlutterBoundary, Error> {
        use rayon::prelude::*;
        // Every condition keeps its branches (four arrays over the speeds, at least 200 points
        // for the k method): refused up front when they cannot fit, not after hours of work.
        let points = match self.options.method {
            FlutterMethod::K => self.speeds_m_s.len().max(200),
            _ => self.speeds_m_s.len(),
        };
        crate::limits::check_memory(
            "conditions",
            &format!("the flutter boundary of {} conditions", conditions.len()),
            conditions.len() as f64 * (self.basis().len() * points * 32 + 1024) as f64,
        )?;
        let token = crate::cancel::current().unwrap_or_default();
        let conditions = conditions
            .par_iter()
            .map(|air| {
                token.check()?;
                let rho = air.density_kg_m3()?;
                let alt = match air {
                    Air::Altitude(h) => Some(*h),
                    Air::Density(_) => None,
                };
                let r = self.at(rho, alt);
                done();
                r
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(FlutterBoundary {
            method: self.options.method,
            conditions,
        })
    }
}

/// Flutter and divergence of `model` at one density: the one call behind `flexwing flutter`.
pub fn flutter(model: &Model, options: &FlutterOptions) -> Result<FlutterResult, Error> {
    FlutterAnalysis::new(model, options)?.run()
}

/// The flutter boundary of `model` over densities or altitudes (`options.air` is not used).
pub fn flutter_boundary(
    model: &Model,
    options: &FlutterOptions,
    conditions: &[Air],
) -> Result<FlutterBoundary, Error> {
    FlutterAnalysis::new(model, options)?.boundary(conditions, &|| {})
}

/// The relative difference between the held-flap divergence speeds in the r-mode basis and in
/// physical coordinates above which the coupled (modal) divergence speed with flap DoFs carries
/// a warning: 0.1 %, the accuracy a flutter report quotes speeds to.
const DIVERGENCE_TRUNCATION_WARN: f64 = 1e-3;

/// The divergence speed: strip theory's physical-coordinate solver (aero/divergence.rs), or, for
/// an operator that only exists in the modal basis (the doublet lattice), the modal problem
/// (Ω² + ρU² K̂_s) η = 0, K̂_s = the operator's steady stiffness per ρU² (mass-normalised modes):
/// U_D = 1/√(ρμ) for the largest real positive eigenvalue μ of Ω⁻²(−K̂_s). It converges to the
/// physical one as modes are added (the torsion modes carry it).
enum DivergenceSolver {
    Strip(Box<Divergence>),
    Modal {
        stiffness: Mat<f64>,
        omega_rad_s: Vec<f64>,
    },
}

impl DivergenceSolver {
    fn speed(&self, rho: f64) -> Result<Option<f64>, Error> {
        match self {
            DivergenceSolver::Strip(d) => d.speed(rho),
            DivergenceSolver::Modal {
                stiffness,
                omega_rad_s,
            } => {
                let n = omega_rad_s.len();
                let a = Mat::from_fn(n, n, |i, j| -stiffness[(i, j)] / omega_rad_s[i].powi(2));
                let ev = a.eigenvalues().map_err(|_| Error::NoConvergence {
                    what: "modal divergence eigenvalues".into(),
                })?;
                let top = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
                let mu = ev
                    .iter()
                    .filter(|z| z.im.abs() <= 1e-8 * z.norm() && z.re > 1e-10 * top)
                    .map(|z| z.re)
                    .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
                Ok(match mu {
                    Some(mu) if rho > 0.0 => Some(1.0 / (rho * mu).sqrt()),
                    _ => None,
                })
            }
        }
    }
}

/// Speeds of a sweep: at least two, ascending, within the flight bounds.
fn check_speeds(v: &[f64]) -> Result<Vec<f64>, Error> {
    use crate::model::{MAX_SPEED_M_S, MIN_SPEED_M_S};
    let bad = |m: String| -> Error {
        InputError::new("speeds_m_s", m)
            .hint(format!(
                "at least two ascending speeds within {MIN_SPEED_M_S}..={MAX_SPEED_M_S} m/s"
            ))
            .into()
    };
    if v.len() < 2 {
        return Err(bad(format!("{} speeds given, need at least 2", v.len())));
    }
    for u in v {
        super::check_speed("speeds_m_s", *u)?;
    }
    if v.windows(2).any(|w| w[1] <= w[0]) {
        return Err(bad("speeds must be ascending".into()));
    }
    Ok(v.to_vec())
}
