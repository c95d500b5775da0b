//! Case file → validated [`Model`]. The analyses never re-check what is checked here.
//!
//! Nodes are numbered 1..=n from the root in user-facing text (`node = 5`, `5.v`); inside the
//! library they are 0-based indices (node 0 = root).

pub mod case;
pub mod overrides;

use std::path::Path;

pub use case::{
    ActuatorSpec, AeroSpec, Case, DampingSpec, DlmSpec, FlapSpec, NodeSpec, PointMassSpec,
    SectionSpec, SegmentSpec, SpringValue, SupportSpec, TypicalSectionSpec, ZetaSpec,
};

use crate::error::{Error, InputError};

/// Stiffness and inertia of a spanwise station (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionProps {
    /// Bending stiffness EI (N·m²).
    pub ei: f64,
    /// Torsional stiffness GJ (N·m²/rad).
    pub gj: f64,
    /// Mass per length (kg/m).
    pub m: f64,
    /// Polar mass moment of inertia per length about the elastic axis (kg·m).
    pub j: f64,
    /// CG offset aft of the elastic axis (m).
    pub cg_offset_m: f64,
}

impl SectionProps {
    /// Static unbalance per length S = m·e (kg).
    pub fn static_unbalance(&self) -> f64 {
        self.m * self.cg_offset_m
    }
}

/// Strip aerodynamics of a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StripAero {
    pub chord_m: f64,
    /// Elastic axis, fraction of chord from the leading edge.
    pub elastic_axis: f64,
    /// Lift-curve slope (1/rad).
    pub lift_slope: f64,
}

impl StripAero {
    /// Semichord b (m).
    pub fn semichord_m(&self) -> f64 {
        0.5 * self.chord_m
    }
    /// Theodorsen's a: elastic-axis position in semichords aft of mid-chord.
    pub fn a(&self) -> f64 {
        2.0 * self.elastic_axis - 1.0
    }
}

/// A trailing-edge flap over [start, end] along the span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flap {
    pub start_m: f64,
    pub end_m: f64,
    /// Hinge line, fraction of chord from the leading edge.
    pub hinge: f64,
    /// I_β: moment of inertia about the hinge per unit span (kg·m²/m).
    pub inertia_kg_m: f64,
    /// S_β: static moment about the hinge per unit span (kg·m/m), CG aft of the hinge positive.
    pub static_moment_kg: f64,
    /// Servo-to-flap spring (N·m/rad); `None` for an irreversible servo.
    pub hinge_stiffness_n_m_rad: Option<f64>,
}

impl Flap {
    /// Theodorsen's c: the hinge in semichords aft of mid-chord.
    pub fn c(&self) -> f64 {
        2.0 * self.hinge - 1.0
    }
}

/// Servo from flap command to flap angle: first order β̇ = ω(β_c − β) or second order
/// β̈ + 2ζω β̇ + ω² β = ω² β_c.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    /// 1 or 2.
    pub order: u8,
    pub omega_rad_s: f64,
    pub zeta: f64,
    /// Position limit (rad) for nonlinear time simulation.
    pub max_angle_rad: Option<f64>,
    /// Rate limit (rad/s) for nonlinear time simulation.
    pub max_rate_rad_s: Option<f64>,
}

/// Largest flight speed a case or `--speeds` may ask for (m/s): far above any subsonic strip
/// theory, low enough that U², ρU² and k = ωb/U stay well inside f64.
pub const MAX_SPEED_M_S: f64 = 1e5;
/// The lowest flight speed analysed (m/s): below it the reduced frequency k = ωb/U overflows
/// (a speed of 1e-320 m/s gave k = inf in the flutter table).
pub const MIN_SPEED_M_S: f64 = 1e-3;

/// Flight condition and default speed sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flight {
    pub density_kg_m3: f64,
    pub speed_min_m_s: f64,
    pub speed_max_m_s: f64,
    pub speed_count: usize,
    /// Flight Mach number (0 <= M < 1; 0 = incompressible).
    pub mach: f64,
}

impl Default for Flight {
    /// Sea level, 10 to 300 m/s in 100 speeds: for cases with aerodynamic data and no `[aero]`.
    fn default() -> Self {
        Flight {
            density_kg_m3: 1.225,
            speed_min_m_s: 10.0,
            speed_max_m_s: 300.0,
            speed_count: 100,
            mach: 0.0,
        }
    }
}

impl Flight {
    /// The speed sweep: `speed_count` (≥ 2) equally spaced speeds from min to max (m/s).
    pub fn speeds_m_s(&self) -> Vec<f64> {
        let count = self.speed_count.max(2);
        (0..count)
            .map(|i| {
                self.speed_min_m_s
                    + (self.speed_max_m_s - self.speed_min_m_s) * i as f64 / (count - 1) as f64
            })
            .collect()
    }
}

/// The aerodynamic theory of the flutter analyses (`aero.theory`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AeroTheory {
    /// Theodorsen strip theory on the beam (aero/strip.rs).
    #[default]
    Strip,
    /// The doublet-lattice lifting surface (aero/dlm).
    Dlm,
}

impl AeroTheory {
    /// Whether the theory's operator is tabulated in k (the doublet lattice): its time-domain
    /// plant is then a rational-function fit of the table, not Jones' per-strip lags.
    pub fn tabulated(self) -> bool {
        matches!(self, AeroTheory::Dlm)
    }

    /// Whether the theory models the wing as a lifting surface of boxes (the doublet lattice:
    /// its planform and pressures can be drawn).
    pub fn lifting_surface(self) -> bool {
        matches!(self, AeroTheory::Dlm)
    }

    /// The theory in words, for reports.
    pub fn describe(self) -> &'static str {
        match self {
            AeroTheory::Dlm => "doublet-lattice aerodynamics",
            AeroTheory::Strip => "Theodorsen strip theory",
        }
    }
}

impl AeroTheory {
    pub fn name(self) -> &'static str {
        match self {
            AeroTheory::Strip => "strip",
            AeroTheory::Dlm => "dlm",
        }
    }
}

/// Spanwise strip spacing of the doublet lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    Uniform,
    /// y = L sin(π s/2) at equal steps of s: finer toward the tip.
    Cosine,
}

/// The root boundary of the doublet lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RootBoundary {
    /// A reflection plane at y = 0 (the symmetric image wing; a wing on a wind-tunnel wall or a
    /// symmetric aircraft).
    Wall,
    /// An isolated wing: the root is a free edge.
    Free,
}

/// Validated `[aero.dlm]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DlmSettings {
    pub chordwise_panels: usize,
    pub spanwise_panels: usize,
    pub spacing: Spacing,
    pub root: RootBoundary,
    /// Ascending, the first 0.
    pub reduced_frequencies: Vec<f64>,
    /// No `reduced_frequencies` in the case: the lattice tabulates what each analysis needs
    /// (`aero::dlm::DlmOperator::covering`), from `reduced_frequencies` (the default list) on.
    pub automatic_table: bool,
}

/// Default `aero.dlm.reduced_frequencies`.
pub const DEFAULT_REDUCED_FREQUENCIES: [f64; 12] = [
    0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0,
];
/// Most boxes of a lattice (chordwise × strips, flap splits included): the AIC is a dense complex
/// n² matrix per reduced frequency (5000 boxes: 400 MB).
pub const MAX_DLM_BOXES: usize = 5000;
/// Highest tabulated reduced frequency (the DLM's box-size criterion fails long before).
pub const MAX_REDUCED_FREQUENCY: f64 = 100.0;

impl Default for DlmSettings {
    fn default() -> Self {
        DlmSettings {
            chordwise_panels: 8,
            spanwise_panels: 30,
            spacing: Spacing::Uniform,
            root: RootBoundary::Wall,
            reduced_frequencies: DEFAULT_REDUCED_FREQUENCIES.to_vec(),
            automatic_table: true,
        }
    }
}

/// A validated segment: `elements` equal elements of `length_m / elements`.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub length_m: f64,
    pub elements: usize,
    pub props: SectionProps,
    pub aero: Option<StripAero>,
}

/// One beam element between nodes `index` and `index + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    pub length_m: f64,
    pub segment: usize,
    pub props: SectionProps,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    /// 0-based node index.
    pub node: usize,
    pub mass_kg: f64,
    /// Polar inertia about the elastic axis (kg·m²).
    pub inertia_kg_m2: f64,
    /// CG offset aft of the elastic axis (m).
    pub offset_m: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Support {
    /// Root DoFs eliminated.
    Clamped,
    /// Root DoFs kept, with `stiffness_factor·max diag K` and `mass_factor·max diag M` added.
    Penalty {
        stiffness_factor: f64,
        mass_factor: f64,
    },
    /// An elastic root: `k[d]` is the spring on root DoF `d` ([`crate::assembly::Dof`] order v,
    /// θ, φ; N/m, N·m/rad, N·m/rad), `None` where that DoF is clamped (eliminated). Every given
    /// spring is > 0: a free direction (k = 0) is refused at validation (rigid-body modes).
    Springs { k: [Option<f64>; 3] },
}

impl Support {
    /// Whether root DoF `dof` (0 = v, 1 = θ, 2 = φ) is kept as an equation.
    pub fn keeps_root_dof(&self, dof: usize) -> bool {
        match self {
            Support::Clamped => false,
            Support::Penalty { .. } => true,
            Support::Springs { k } => k[dof].is_some(),
        }
    }
}

/// Damping ratios for the modal damping model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalDamping {
    /// ζ for modes 1, 2, … as far as given.
    pub per_mode: Vec<f64>,
    /// ζ for every mode past `per_mode`.
    pub rest: f64,
}

impl ModalDamping {
    pub fn zeta(&self, mode: usize) -> f64 {
        self.per_mode.get(mode).copied().unwrap_or(self.rest)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Damping {
    None,
    Rayleigh { a0: f64, a1: f64 },
    Modal(ModalDamping),
    Structural { g: f64 },
}

impl Damping {
    /// True when the model has no damping at all (C = 0 and g = 0): responses are then
    /// undamped, a Bode phase a 0/±180° square wave and its peaks as high as the grid allows.
    pub fn is_undamped(&self) -> bool {
        match self {
            Damping::None => true,
            Damping::Rayleigh { a0, a1 } => *a0 == 0.0 && *a1 == 0.0,
            Damping::Modal(m) => m.rest == 0.0 && m.per_mode.iter().all(|z| *z == 0.0),
            Damping::Structural { g } => *g == 0.0,
        }
    }

    /// What damping a response uses, in one line for captions and reports.
    pub fn describe(&self) -> String {
        if self.is_undamped() {
            return "undamped (no damping in the case file)".into();
        }
        match self {
            Damping::None => unreachable!("undamped, handled above"),
            Damping::Rayleigh { a0, a1 } => {
                format!("Rayleigh damping C = a₀M + a₁K, a₀ = {a0} 1/s, a₁ = {a1} s")
            }
            Damping::Modal(m) => {
                let given: Vec<String> = m.per_mode.iter().map(|z| format!("{z}")).collect();
                if given.is_empty() {
                    format!("modal damping ζ = {} in every mode", m.rest)
                } else {
                    format!(
                        "modal damping ζ = {} in modes 1–{}, {} beyond",
                        given.join(", "),
                        given.len(),
                        m.rest
                    )
                }
            }
            Damping::Structural { g } => format!("structural damping g = {g}: K(1 + ig)"),
        }
    }
}

/// Stiffness factor of the lowered section's beam: EI = RIGID·k_v·L³ and GJ = RIGID·k_φ·L, so the
/// beam's compliance in series with the root springs is k_spring/k_beam ≤ 1/RIGID = 1e-13 (the
/// cantilever's tip stiffnesses are 3EI/L³ in bending and GJ/L in torsion, both ≥ RIGID × the
/// spring), and the section's frequencies move by about half that, 5e-14, relative. The beam's own
/// modes lie √(RIGID) ≈ 3e6 × higher than the section's.
pub const SECTION_RIGID_FACTOR: f64 = 1e13;

/// Smallest ratio of the lowest dropped (beam) frequency to the highest section frequency
/// accepted by the modal analyses of a section: below it the "rigid" beam is not rigid.
pub const SECTION_MODE_SEPARATION: f64 = 1e5;

/// A `[section]` case as the model remembers it: the textbook quantities of the pitch–plunge
/// typical section (Hodges & Pierce, Introduction to Structural Dynamics and Aeroelasticity,
/// §5.1; Bisplinghoff, Ashley & Halfman §9-2). The structure itself is lowered to a rigid
/// one-element wing of span `span_m` on root springs k_v = k_h·span, k_φ = k_α·span (θ clamped),
/// whose constant v and φ are exactly the section's plunge and pitch: h = −v (h down), α = φ
/// (nose up). Strip theory on that one uniform rigid strip is Theodorsen's 2-D theory itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TypicalSection {
    pub chord_m: f64,
    /// Elastic axis, fraction of the chord from the leading edge.
    pub elastic_axis: f64,
    /// CG aft of the elastic axis (m).
    pub cg_offset_m: f64,
    /// Mass per unit span (kg/m).
    pub m_kg_m: f64,
    /// I_α about the elastic axis per unit span (kg·m).
    pub j_kg_m: f64,
    /// k_h per unit span (N/m²).
    pub k_plunge: f64,
    /// k_α per unit span (N·m/rad/m).
    pub k_pitch: f64,
    pub lift_slope: f64,
    /// The span (m): given, or 1 m (per-unit-span values) when `span_given` is false.
    pub span_m: f64,
    pub span_given: bool,
}

impl TypicalSection {
    /// Semichord b (m).
    pub fn semichord_m(&self) -> f64 {
        0.5 * self.chord_m
    }
    /// a: the elastic axis in semichords aft of mid-chord.
    pub fn a(&self) -> f64 {
        2.0 * self.elastic_axis - 1.0
    }
    /// x_α: the CG in semichords aft of the elastic axis.
    pub fn x_alpha(&self) -> f64 {
        self.cg_offset_m / self.semichord_m()
    }
    /// r_α² = I_α/(m b²).
    pub fn r_alpha2(&self) -> f64 {
        self.j_kg_m / (self.m_kg_m * self.semichord_m().powi(2))
    }
    /// Uncoupled plunge frequency ω_h = √(k_h/m) (rad/s).
    pub fn omega_h_rad_s(&self) -> f64 {
        (self.k_plunge / self.m_kg_m).sqrt()
    }
    /// Uncoupled pitch frequency ω_α = √(k_α/I_α) (rad/s).
    pub fn omega_alpha_rad_s(&self) -> f64 {
        (self.k_pitch / self.j_kg_m).sqrt()
    }
    /// Mass ratio μ = m/(πρb²) at density ρ (kg/m³); infinite in vacuum.
    pub fn mass_ratio(&self, density_kg_m3: f64) -> f64 {
        self.m_kg_m / (std::f64::consts::PI * density_kg_m3 * self.semichord_m().powi(2))
    }
    /// Degrees of freedom of the section: plunge, pitch, and one per flap on a hinge spring.
    pub fn dof_count(flaps: &[Flap]) -> usize {
        2 + flaps
            .iter()
            .filter(|f| f.hinge_stiffness_n_m_rad.is_some())
            .count()
    }
    /// The section's quantities in one line for `check`, `modes` and the report.
    pub fn describe(&self, density_kg_m3: Option<f64>) -> String {
        let span = if self.span_given {
            format!("span {} m", self.span_m)
        } else {
            "per unit span".to_string()
        };
        let mu = density_kg_m3
            .filter(|r| *r > 0.0)
            .map(|r| format!(", μ = {:.6} at ρ = {r} kg/m³", self.mass_ratio(r)))
            .unwrap_or_default();
        format!(
            "typical section ({span}): b = {} m, a = {:.6}, x_α = {:.6}, r_α² = {:.6}{mu}, \
             ω_h = {:.6} rad/s, ω_α = {:.6} rad/s (uncoupled)",
            self.semichord_m(),
            self.a(),
            self.x_alpha(),
            self.r_alpha2(),
            self.omega_h_rad_s(),
            self.omega_alpha_rad_s()
        )
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub title: String,
    pub description: String,
    pub segments: Vec<Segment>,
    /// Elements root to tip; element e joins nodes e and e + 1.
    pub elements: Vec<Element>,
    /// Spanwise node positions from the root (m).
    pub node_x_m: Vec<f64>,
    pub point_masses: Vec<PointMass>,
    pub support: Support,
    pub damping: Damping,
    pub flight: Option<Flight>,
    pub flaps: Vec<Flap>,
    pub actuator: Actuator,
    /// `aero.theory` (strip when there is no `[aero]`).
    pub aero_theory: AeroTheory,
    /// `[aero.dlm]`, defaults where not given (used when the theory is the doublet lattice).
    pub dlm: DlmSettings,
    /// `Some` for a `[section]` case: the structure above is its lowering (see
    /// [`TypicalSection`]).
    pub section: Option<TypicalSection>,
}

impl Model {
    pub fn node_count(&self) -> usize {
        self.node_x_m.len()
    }
    pub fn span_m(&self) -> f64 {
        *self.node_x_m.last().unwrap_or(&0.0)
    }
    /// Total structural mass including point masses (kg).
    pub fn total_mass_kg(&self) -> f64 {
        let beam: f64 = self.elements.iter().map(|e| e.props.m * e.length_m).sum();
        beam + self.point_masses.iter().map(|p| p.mass_kg).sum::<f64>()
    }

    /// Reads and validates a case file.
    pub fn load(path: &Path) -> Result<Model, Error> {
        Self::from_toml_str(&case::read_text(path)?, Some(path))
    }

    pub fn from_toml_str(text: &str, file: Option<&Path>) -> Result<Model, Error> {
        overrides::model_from_table(&case::parse_table(text, file)?, text, file, &[])
    }

    /// Validates a case. Errors carry the field path; [`Model::from_toml_str`] adds the location.
    pub fn from_case(case: &Case) -> Result<Model, InputError> {
        if let Some(spec) = &case.section {
            let (lowered, section) = lower_section(case, spec)?;
            let mut model = Model::from_case(&lowered)?;
            model.section = Some(section);
            if model.title == "untitled wing" {
                model.title = "untitled typical section".into();
            }
            return Ok(model);
        }
        if case.segments.is_empty() {
            return Err(InputError::new("segment", "the wing has no segments")
                .hint("add at least one [[segment]] table with length and elements"));
        }
        let mut segments = Vec::with_capacity(case.segments.len());
        for (i, s) in case.segments.iter().enumerate() {
            segments.push(validate_segment(s, &format!("segment[{i}]"))?);
        }
        // The memory the whole model will need, before any of it is allocated.
        let total: f64 = segments.iter().map(|s| s.elements as f64).sum();
        let largest = (0..segments.len())
            .max_by_key(|&i| (segments[i].elements, std::cmp::Reverse(i)))
            .unwrap_or(0);
        crate::limits::check_memory(
            &format!("segment[{largest}].elements"),
            &format!("a model of {total} elements"),
            total * crate::limits::BYTES_PER_ELEMENT,
        )
        .map_err(|e| match e {
            Error::Input(i) => *i,
            e => InputError::new("elements", e.to_string()),
        })?;
        let mut elements = Vec::new();
        let mut node_x_m = vec![0.0];
        for (si, s) in segments.iter().enumerate() {
            let l = s.length_m / s.elements as f64;
            let x0 = *node_x_m.last().unwrap();
            for e in 0..s.elements {
                elements.push(Element {
                    length_m: l,
                    segment: si,
                    props: s.props,
                });
                // Positions from the segment start, so round-off does not accumulate.
                node_x_m.push(if e + 1 == s.elements {
                    x0 + s.length_m
                } else {
                    x0 + l * (e + 1) as f64
                });
            }
        }
        let n_nodes = node_x_m.len();
        let mut point_masses = Vec::new();
        for (i, p) in case.point_masses.iter().enumerate() {
            let f = format!("point_mass[{i}]");
            let node = resolve_node(&p.node, n_nodes)
                .map_err(|msg| InputError::new(format!("{f}.node"), msg))?;
            positive(p.mass, &format!("{f}.mass"), "kg")?;
            non_negative(p.inertia, &format!("{f}.inertia"), "kg·m²")?;
            finite(p.offset, &format!("{f}.offset"), "m")?;
            if p.inertia < p.mass * p.offset * p.offset {
                return Err(InputError::new(format!("{f}.inertia"), format!("{} kg·m² is less than mass·offset² = {} kg·m²: the mass matrix would not be positive definite", p.inertia, p.mass * p.offset * p.offset))
                    .hint("inertia is about the elastic axis and includes mass·offset²"));
            }
            point_masses.push(PointMass {
                node,
                mass_kg: p.mass,
                inertia_kg_m2: p.inertia,
                offset_m: p.offset,
            });
        }
        let support = match &case.support {
            SupportSpec::Clamped => Support::Clamped,
            SupportSpec::Penalty {
                stiffness_factor,
                mass_factor,
            } => {
                positive(*stiffness_factor, "support.stiffness_factor", "")?;
                non_negative(*mass_factor, "support.mass_factor", "")?;
                Support::Penalty {
                    stiffness_factor: *stiffness_factor,
                    mass_factor: *mass_factor,
                }
            }
            SupportSpec::Springs {
                k_v,
                k_theta,
                k_phi,
            } => Support::Springs {
                k: [
                    validate_spring(k_v.as_ref(), "support.k_v", "N/m")?,
                    validate_spring(k_theta.as_ref(), "support.k_theta", "N·m/rad")?,
                    validate_spring(k_phi.as_ref(), "support.k_phi", "N·m/rad")?,
                ],
            },
        };
        let damping = validate_damping(&case.damping)?;
        let flight = case.aero.as_ref().map(validate_flight).transpose()?;
        let span = *node_x_m.last().unwrap();
        let mut flaps = Vec::new();
        for (i, f) in case.flaps.iter().enumerate() {
            let p = format!("flap[{i}]");
            let start = f.start.ok_or_else(|| {
                InputError::new(
                    format!("{p}.start"),
                    "missing: the flap's spanwise start (m)",
                )
            })?;
            let end = f.end.ok_or_else(|| {
                InputError::new(format!("{p}.end"), "missing: the flap's spanwise end (m)")
            })?;
            finite(start, &format!("{p}.start"), "m")?;
            finite(end, &format!("{p}.end"), "m")?;
            if start < 0.0 || end > span * (1.0 + 1e-12) || end <= start {
                return Err(InputError::new(
                    format!("{p}.end"),
                    format!(
                        "flap span {}..{} m must lie inside the wing 0..{span} m, start < end",
                        start, end
                    ),
                ));
            }
            finite(f.hinge, &format!("{p}.hinge"), "")?;
            if !(f.hinge > 0.0 && f.hinge < 1.0) {
                return Err(InputError::new(
                    format!("{p}.hinge"),
                    format!(
                        "hinge must lie inside the chord (0 < x/c < 1), got {}",
                        f.hinge
                    ),
                ));
            }
            let covered = segments_over(&segments, start, end.min(span));
            if covered.iter().any(|&si| segments[si].aero.is_none()) {
                return Err(InputError::new(
                    format!("{p}.start"),
                    "the flap spans a segment without chord (no aerodynamics)",
                )
                .hint("give chord and elastic_axis on every segment the flap covers"));
            }
            let inertia =
                non_negative(f.inertia.unwrap_or(0.0), &format!("{p}.inertia"), "kg·m²/m")?;
            let static_moment = finite(
                f.static_moment.unwrap_or(0.0),
                &format!("{p}.static_moment"),
                "kg·m/m",
            )?;
            let hinge_stiffness = f
                .hinge_stiffness
                .map(|k| positive(k, &format!("{p}.hinge_stiffness"), "N·m/rad"))
                .transpose()?;
            if hinge_stiffness.is_some() && inertia <= 0.0 {
                return Err(InputError::new(
                    format!("{p}.inertia"),
                    "a flap on a hinge spring is a degree of freedom and needs inertia > 0 (kg·m²/m)",
                )
                .hint("give the flap's inertia about the hinge, or drop hinge_stiffness for an irreversible servo"));
            }
            flaps.push(Flap {
                start_m: start,
                end_m: end.min(span),
                hinge: f.hinge,
                inertia_kg_m: inertia,
                static_moment_kg: static_moment,
                hinge_stiffness_n_m_rad: hinge_stiffness,
            });
        }
        let (aero_theory, dlm) = match &case.aero {
            Some(a) => validate_theory(a)?,
            None => (AeroTheory::Strip, DlmSettings::default()),
        };
        let actuator = match &case.actuator {
            None => Actuator {
                order: 2,
                omega_rad_s: 100.0,
                zeta: 0.7,
                max_angle_rad: None,
                max_rate_rad_s: None,
            },
            Some(a) => Actuator {
                order: match a.order.unwrap_or(2) {
                    1 => 1,
                    2 => 2,
                    o => {
                        return Err(InputError::new(
                            "actuator.order",
                            format!("must be 1 or 2, got {o}"),
                        ));
                    }
                },
                omega_rad_s: positive(a.omega, "actuator.omega", "rad/s")?,
                zeta: positive(a.zeta.unwrap_or(0.7), "actuator.zeta", "")?,
                max_angle_rad: a
                    .max_angle
                    .map(|v| positive(v, "actuator.max_angle", "rad"))
                    .transpose()?,
                max_rate_rad_s: a
                    .max_rate
                    .map(|v| positive(v, "actuator.max_rate", "rad/s"))
                    .transpose()?,
            },
        };
        Ok(Model {
            title: case.title.clone().unwrap_or_else(|| "untitled wing".into()),
            description: case.description.clone().unwrap_or_default(),
            segments,
            elements,
            node_x_m,
            point_masses,
            support,
            damping,
            flight,
            flaps,
            actuator,
            aero_theory,
            dlm,
            section: None,
        })
    }

    /// The seed paper's wing (Table 1): 4 elements of 0.356 m, w = 0.26 m, h = 0.0065 m,
    /// E = 2.34e10 Pa, G = 4.05e6 Pa, m = 0.94 kg/m, j from the cross-section
    /// (m(w² + h²)/12 ≈ 0.0053 kg·m, Table 1 rounds it to 0.005), Rayleigh a₀ = a₁ = 1e-4.
    pub fn paper_wing() -> Model {
        Model::from_case(&paper_wing_case()).expect("the built-in paper wing is valid")
    }
}

/// The case behind [`Model::paper_wing`]; `examples/paper_wing.toml` writes the same.
pub fn paper_wing_case() -> Case {
    Case {
        title: Some("Paper wing (Table 1)".into()),
        description: Some(
            "Flexible wing of 'Finite Element Method Based Modeling of a Flexible Wing Structure': \
             4 elements of 0.356 m, rectangular section 0.26 m x 0.0065 m."
                .into(),
        ),
        section: None,
        segments: vec![SegmentSpec {
            length: 4.0 * 0.356,
            elements: 4,
            m: Some(0.94),
            section: Some(SectionSpec {
                width: 0.26,
                height: 0.0065,
                e: Some(2.34e10),
                g: Some(4.05e6),
                density: None,
            }),
            ..Default::default()
        }],
        point_masses: vec![],
        support: SupportSpec::Clamped,
        damping: DampingSpec::Rayleigh { a0: 1e-4, a1: 1e-4 },
        aero: None,
        flaps: vec![],
        actuator: None,
        control: None,
    }
}

/// Indices of the segments that overlap [a, b] (m).
fn segments_over(segments: &[Segment], a: f64, b: f64) -> Vec<usize> {
    let mut x0 = 0.0;
    let mut out = Vec::new();
    for (i, s) in segments.iter().enumerate() {
        let x1 = x0 + s.length_m;
        if x1 > a && x0 < b {
            out.push(i);
        }
        x0 = x1;
    }
    out
}

/// Density of the ISA standard atmosphere (kg/m³) at a geopotential altitude (m), −0.5 to 20 km:
/// troposphere T = 288.15 − 0.0065 h, isothermal 216.65 K above 11 km.
pub fn isa_density(altitude_m: f64) -> f64 {
    const R: f64 = 287.053;
    const G0: f64 = 9.80665;
    let (t0, p0, lapse) = (288.15, 101_325.0, 0.0065);
    if altitude_m <= 11_000.0 {
        let t = t0 - lapse * altitude_m;
        let p = p0 * (t / t0).powf(G0 / (lapse * R));
        p / (R * t)
    } else {
        let t11 = t0 - lapse * 11_000.0;
        let p11 = p0 * (t11 / t0).powf(G0 / (lapse * R));
        let p = p11 * (-G0 * (altitude_m - 11_000.0) / (R * t11)).exp();
        p / (R * t11)
    }
}

fn validate_flight(a: &AeroSpec) -> Result<Flight, InputError> {
    let density_kg_m3 = match (a.density, a.altitude) {
        (Some(_), Some(_)) => {
            return Err(InputError::new(
                "aero.altitude",
                "give density or altitude, not both",
            ));
        }
        (Some(r), None) => {
            finite(r, "aero.density", "kg/m³")?;
            if r < 0.0 {
                return Err(InputError::new(
                    "aero.density",
                    format!("must be >= 0, got {r} kg/m³"),
                ));
            }
            r
        }
        (None, Some(h)) => {
            finite(h, "aero.altitude", "m")?;
            if !(-500.0..=20_000.0).contains(&h) {
                return Err(InputError::new(
                    "aero.altitude",
                    format!("must be within -500..20000 m (ISA model), got {h} m"),
                ));
            }
            isa_density(h)
        }
        (None, None) => 1.225,
    };
    let speed_min_m_s = positive(a.speed_min.unwrap_or(10.0), "aero.speed_min", "m/s")?;
    let speed_max_m_s = positive(a.speed_max.unwrap_or(300.0), "aero.speed_max", "m/s")?;
    for (v, field) in [
        (speed_min_m_s, "aero.speed_min"),
        (speed_max_m_s, "aero.speed_max"),
    ] {
        if !(MIN_SPEED_M_S..=MAX_SPEED_M_S).contains(&v) {
            return Err(InputError::new(
                field,
                format!("must be within {MIN_SPEED_M_S}..={MAX_SPEED_M_S} m/s, got {v} m/s"),
            )
            .hint(format!(
                "flight speeds are {MIN_SPEED_M_S} <= speed_min < speed_max <= {MAX_SPEED_M_S} m/s"
            )));
        }
    }
    if speed_max_m_s <= speed_min_m_s {
        return Err(InputError::new(
            "aero.speed_max",
            format!("speed range {speed_min_m_s}..{speed_max_m_s} m/s is empty or reversed"),
        ));
    }
    let n = a.speed_count.unwrap_or(100);
    if !(2..=1_000_000).contains(&n) {
        return Err(InputError::new(
            "aero.speed_count",
            format!("must be 2..=1000000, got {n}"),
        ));
    }
    let mach = a.mach.unwrap_or(0.0);
    if !(0.0..1.0).contains(&mach) {
        return Err(InputError::new(
            "aero.mach",
            format!("must be 0 <= M < 1 (subsonic), got {mach}"),
        )
        .hint("the aerodynamic theories of flexwing are subsonic"));
    }
    Ok(Flight {
        density_kg_m3,
        speed_min_m_s,
        speed_max_m_s,
        speed_count: n as usize,
        mach,
    })
}

/// `aero.theory` and `[aero.dlm]`.
fn validate_theory(a: &AeroSpec) -> Result<(AeroTheory, DlmSettings), InputError> {
    let theory = match a.theory.as_deref() {
        None | Some("strip") => AeroTheory::Strip,
        Some("dlm") => AeroTheory::Dlm,
        Some(t) => {
            return Err(InputError::new(
                "aero.theory",
                format!("unknown aerodynamic theory \"{t}\""),
            )
            .hint("theory = \"strip\" (Theodorsen strip theory) or \"dlm\" (doublet lattice)"));
        }
    };
    let mut s = DlmSettings::default();
    let Some(d) = &a.dlm else {
        return Ok((theory, s));
    };
    let count = |v: Option<i64>, field: &str, default: usize, max: usize| {
        let n = v.unwrap_or(default as i64);
        if (1..=max as i64).contains(&n) {
            Ok(n as usize)
        } else {
            Err(InputError::new(
                format!("aero.dlm.{field}"),
                format!("must be 1..={max}, got {n}"),
            )
            .hint(format!("the default is {default}")))
        }
    };
    s.chordwise_panels = count(d.chordwise_panels, "chordwise_panels", 8, 100)?;
    s.spanwise_panels = count(d.spanwise_panels, "spanwise_panels", 30, MAX_DLM_BOXES)?;
    // Flap hinges add at most one box per strip, flap ends two strips each.
    if (s.chordwise_panels + 1) * s.spanwise_panels > MAX_DLM_BOXES {
        return Err(InputError::new(
            "aero.dlm.spanwise_panels",
            format!(
                "{} × {} boxes: more than the {MAX_DLM_BOXES} of a dense lattice",
                s.chordwise_panels, s.spanwise_panels
            ),
        )
        .hint("fewer spanwise_panels or chordwise_panels"));
    }
    s.spacing = match d.spacing.as_deref() {
        None | Some("uniform") => Spacing::Uniform,
        Some("cosine") => Spacing::Cosine,
        Some(v) => {
            return Err(
                InputError::new("aero.dlm.spacing", format!("unknown spacing \"{v}\""))
                    .hint("spacing = \"uniform\" or \"cosine\" (finer toward the tip)"),
            );
        }
    };
    s.root = match d.root.as_deref() {
        None | Some("wall") => RootBoundary::Wall,
        Some("free") => RootBoundary::Free,
        Some(v) => {
            return Err(
                InputError::new("aero.dlm.root", format!("unknown root boundary \"{v}\""))
                    .hint("root = \"wall\" (reflection plane at the root) or \"free\""),
            );
        }
    };
    if let Some(k) = &d.reduced_frequencies {
        let field = "aero.dlm.reduced_frequencies";
        let hint = format!(
            "ascending reduced frequencies k = ω b_ref/U from 0.0 up to at most \
             {MAX_REDUCED_FREQUENCY}, e.g. {DEFAULT_REDUCED_FREQUENCIES:?}"
        );
        if k.first() != Some(&0.0) {
            return Err(InputError::new(
                field,
                format!(
                    "must start at 0.0 (the steady stiffness), got {:?}",
                    k.first()
                ),
            )
            .hint(hint));
        }
        if let Some(v) = k
            .iter()
            .find(|v| !(v.is_finite() && (0.0..=MAX_REDUCED_FREQUENCY).contains(*v)))
        {
            return Err(InputError::new(
                field,
                format!("must be finite within 0..={MAX_REDUCED_FREQUENCY}, got {v}"),
            )
            .hint(hint));
        }
        if let Some(w) = k.windows(2).find(|w| w[1] <= w[0]) {
            return Err(InputError::new(
                field,
                format!("must be strictly ascending, got {} then {}", w[0], w[1]),
            )
            .hint(hint));
        }
        s.reduced_frequencies = k.clone();
        s.automatic_table = false;
    }
    Ok((theory, s))
}

/// Validates `[section]` and lowers it to the rigid one-element wing on root springs that
/// [`TypicalSection`] describes. Errors name the `section.*` key the user wrote.
fn lower_section(
    case: &Case,
    s: &TypicalSectionSpec,
) -> Result<(Case, TypicalSection), InputError> {
    let chord_m = positive(s.chord, "section.chord", "m")?;
    let elastic_axis = finite(s.elastic_axis.unwrap_or(0.5), "section.elastic_axis", "")?;
    if !(elastic_axis > 0.0 && elastic_axis < 1.0) {
        return Err(InputError::new(
            "section.elastic_axis",
            format!("must lie inside the chord (0 < x/c < 1), got {elastic_axis}"),
        ));
    }
    let cg_offset_m = finite(s.cg_offset.unwrap_or(0.0), "section.cg_offset", "m")?;
    let cg = elastic_axis + cg_offset_m / chord_m;
    if !(0.0..=1.0).contains(&cg) {
        return Err(InputError::new(
            "section.cg_offset",
            format!("puts the CG at {cg:.3} chords from the leading edge, outside the chord"),
        ));
    }
    let m = positive(s.m, "section.m", "kg/m")?;
    let j = positive(s.j, "section.j", "kg·m")?;
    if j <= m * cg_offset_m * cg_offset_m {
        return Err(InputError::new(
            "section.j",
            format!(
                "{j} kg·m is not more than m·e² = {} kg·m for cg_offset {cg_offset_m} m: the \
                 mass matrix would not be positive definite",
                m * cg_offset_m * cg_offset_m
            ),
        )
        .hint("j is the polar inertia about the elastic axis, j = j_cg + m·e² (r_α² > x_α²)"));
    }
    let k_plunge = positive(s.k_plunge, "section.k_plunge", "N/m per m")?;
    let k_pitch = positive(s.k_pitch, "section.k_pitch", "N·m/rad per m")?;
    let lift_slope = positive(
        s.lift_slope.unwrap_or(2.0 * std::f64::consts::PI),
        "section.lift_slope",
        "1/rad",
    )?;
    let span_m = match s.span {
        Some(l) => positive(l, "section.span", "m")?,
        None => 1.0,
    };
    let (k_v, k_phi) = (k_plunge * span_m, k_pitch * span_m);
    let mut flaps = case.flaps.clone();
    for (i, f) in flaps.iter_mut().enumerate() {
        if f.start.is_some() || f.end.is_some() {
            let key = if f.start.is_some() { "start" } else { "end" };
            return Err(InputError::new(
                format!("flap[{i}].{key}"),
                "a typical section's flap spans the whole section: it has no start or end",
            )
            .hint("remove start and end (hinge, inertia, static_moment, hinge_stiffness stay)"));
        }
        f.start = Some(0.0);
        f.end = Some(span_m);
    }
    let lowered = Case {
        section: None,
        segments: vec![SegmentSpec {
            length: span_m,
            elements: 1,
            ei: Some(SECTION_RIGID_FACTOR * k_v * span_m.powi(3)),
            gj: Some(SECTION_RIGID_FACTOR * k_phi * span_m),
            m: Some(m),
            j: Some(j),
            cg_offset: Some(cg_offset_m),
            chord: Some(chord_m),
            elastic_axis: Some(elastic_axis),
            lift_slope: Some(lift_slope),
            section: None,
        }],
        point_masses: Vec::new(),
        support: SupportSpec::Springs {
            k_v: Some(SpringValue::Stiffness(k_v)),
            k_theta: None,
            k_phi: Some(SpringValue::Stiffness(k_phi)),
        },
        flaps,
        ..case.clone()
    };
    Ok((
        lowered,
        TypicalSection {
            chord_m,
            elastic_axis,
            cg_offset_m,
            m_kg_m: m,
            j_kg_m: j,
            k_plunge,
            k_pitch,
            lift_slope,
            span_m,
            span_given: s.span.is_some(),
        },
    ))
}

/// A root spring: omitted or `"rigid"` → `None` (clamped in that DoF), else a stiffness > 0.
fn validate_spring(
    v: Option<&SpringValue>,
    field: &str,
    unit: &str,
) -> Result<Option<f64>, InputError> {
    match v {
        None => Ok(None),
        Some(SpringValue::Name(n)) if n.trim().eq_ignore_ascii_case("rigid") => Ok(None),
        Some(SpringValue::Name(n)) => Err(InputError::new(
            field,
            format!("expected a stiffness ({unit}) or \"rigid\", got \"{n}\""),
        )
        .hint("omit the key or write \"rigid\" to clamp this root DoF")),
        Some(SpringValue::Stiffness(k)) => {
            finite(*k, field, unit)?;
            if *k == 0.0 {
                // K would be singular: the statics flexibility (modes, static correction,
                // divergence) and every factorization of K need a supported root.
                return Err(InputError::new(
                    field,
                    "0 (a free root direction) gives a rigid-body mode, which flexwing's \
                     analyses do not handle: they all solve with K⁻¹ (statics flexibility)",
                )
                .hint("give a soft spring (> 0) instead, or \"rigid\" to clamp this DoF"));
            }
            positive(*k, field, unit).map(Some)
        }
    }
}

fn finite(v: f64, field: &str, unit: &str) -> Result<f64, InputError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(InputError::new(
            field,
            format!("must be a finite number, got {v} {unit}")
                .trim_end()
                .to_string(),
        ))
    }
}

fn positive(v: f64, field: &str, unit: &str) -> Result<f64, InputError> {
    finite(v, field, unit)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(InputError::new(
            field,
            format!("must be > 0, got {v} {unit}")
                .trim_end()
                .to_string(),
        ))
    }
}

fn non_negative(v: f64, field: &str, unit: &str) -> Result<f64, InputError> {
    finite(v, field, unit)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(InputError::new(
            field,
            format!("must be >= 0, got {v} {unit}")
                .trim_end()
                .to_string(),
        ))
    }
}

/// Resolves a user node name (1-based number, `root`, `tip`) to a 0-based index.
pub fn resolve_node(node: &NodeSpec, n_nodes: usize) -> Result<usize, String> {
    match node {
        NodeSpec::Number(k) if *k >= 1 && (*k as u64) <= n_nodes as u64 => Ok(*k as usize - 1),
        NodeSpec::Number(k) => Err(format!(
            "node {k} does not exist (nodes are 1..={n_nodes}, 1 = root)"
        )),
        NodeSpec::Name(s) => match s.trim().to_ascii_lowercase().as_str() {
            "root" => Ok(0),
            "tip" => Ok(n_nodes - 1),
            other => match other.parse::<i64>() {
                Ok(k) => resolve_node(&NodeSpec::Number(k), n_nodes),
                Err(_) => Err(format!(
                    "'{s}' is not a node (use 1..={n_nodes}, 'root' or 'tip')"
                )),
            },
        },
    }
}

fn validate_segment(s: &SegmentSpec, f: &str) -> Result<Segment, InputError> {
    let length_m = positive(s.length, &format!("{f}.length"), "m")?;
    if s.elements < 1 {
        return Err(InputError::new(
            format!("{f}.elements"),
            format!("must be at least 1, got {}", s.elements),
        ));
    }
    if s.elements > 50_000_000 {
        return Err(InputError::new(
            format!("{f}.elements"),
            format!("{} elements is more than this machine can hold", s.elements),
        ));
    }
    let section = s.section.as_ref();
    if let Some(sec) = section {
        positive(sec.width, &format!("{f}.section.width"), "m")?;
        positive(sec.height, &format!("{f}.section.height"), "m")?;
        if let Some(e) = sec.e {
            positive(e, &format!("{f}.section.E"), "Pa")?;
        }
        if let Some(g) = sec.g {
            positive(g, &format!("{f}.section.G"), "Pa")?;
        }
        if let Some(rho) = sec.density {
            positive(rho, &format!("{f}.section.density"), "kg/m³")?;
        }
    }
    // Each property: given directly, or derived from the section, never both.
    let pick = |direct: Option<f64>,
                derived: Option<f64>,
                key: &str,
                from: &str,
                unit: &str|
     -> Result<f64, InputError> {
        match (direct, derived) {
            (Some(v), None) => positive(v, &format!("{f}.{key}"), unit),
            (None, Some(v)) => Ok(v),
            (Some(_), Some(_)) => Err(InputError::new(
                format!("{f}.{key}"),
                format!("given both directly and through section.{from}"),
            )
            .hint(format!("remove {key} or section.{from}"))),
            (None, None) => Err(InputError::new(
                format!("{f}.{key}"),
                format!("missing: give {key} ({unit}) or section.{from}"),
            )),
        }
    };
    let wh = section.map(|s| (s.width, s.height));
    let ei = pick(
        s.ei,
        section
            .and_then(|s| s.e)
            .map(|e| e * s_w(wh) * s_h(wh).powi(3) / 12.0),
        "EI",
        "E",
        "N·m²",
    )?;
    let gj = pick(
        s.gj,
        section
            .and_then(|s| s.g)
            .map(|g| g * s_w(wh) * s_h(wh) * (s_w(wh).powi(2) + s_h(wh).powi(2)) / 12.0),
        "GJ",
        "G",
        "N·m²",
    )?;
    let m = pick(
        s.m,
        section
            .and_then(|s| s.density)
            .map(|rho| rho * s_w(wh) * s_h(wh)),
        "m",
        "density",
        "kg/m",
    )?;
    let cg_offset_m = finite(s.cg_offset.unwrap_or(0.0), &format!("{f}.cg_offset"), "m")?;
    // j about the elastic axis: direct, or the section's m(w² + h²)/12 about its centroid plus
    // the parallel-axis term m·e² for a CG offset.
    let j = match (s.j, wh) {
        (Some(j), _) => positive(j, &format!("{f}.j"), "kg·m")?,
        (None, Some((w, h))) => m * (w * w + h * h) / 12.0 + m * cg_offset_m * cg_offset_m,
        (None, None) => {
            return Err(InputError::new(
                format!("{f}.j"),
                "missing: give j (kg·m) or a section",
            ));
        }
    };
    let aero = match (s.chord, s.elastic_axis, s.lift_slope) {
        (None, None, None) => None,
        (None, _, _) => {
            return Err(InputError::new(
                format!("{f}.chord"),
                "missing: elastic_axis or lift_slope given without a chord (m)",
            ));
        }
        (Some(c), ea, slope) => {
            let chord_m = positive(c, &format!("{f}.chord"), "m")?;
            let elastic_axis = finite(ea.unwrap_or(0.5), &format!("{f}.elastic_axis"), "")?;
            if !(elastic_axis > 0.0 && elastic_axis < 1.0) {
                return Err(InputError::new(
                    format!("{f}.elastic_axis"),
                    format!("must lie inside the chord (0 < x/c < 1), got {elastic_axis}"),
                ));
            }
            let cg = elastic_axis + cg_offset_m / chord_m;
            if !(0.0..=1.0).contains(&cg) {
                return Err(InputError::new(
                    format!("{f}.cg_offset"),
                    format!(
                        "puts the CG at {cg:.3} chords from the leading edge, outside the chord"
                    ),
                ));
            }
            let lift_slope = positive(
                slope.unwrap_or(2.0 * std::f64::consts::PI),
                &format!("{f}.lift_slope"),
                "1/rad",
            )?;
            Some(StripAero {
                chord_m,
                elastic_axis,
                lift_slope,
            })
        }
    };
    // Positive kinetic energy of a section: j ≥ m·e² (the polar inertia about the elastic axis
    // includes the parallel-axis term of the CG offset).
    if j < m * cg_offset_m * cg_offset_m {
        return Err(InputError::new(format!("{f}.j"), format!("{j} kg·m is less than m·e² = {} kg·m for cg_offset {cg_offset_m} m: the mass matrix would not be positive definite", m * cg_offset_m * cg_offset_m))
            .hint("j is the polar inertia about the elastic axis, j = j_cg + m·e²"));
    }
    Ok(Segment {
        length_m,
        elements: s.elements as usize,
        props: SectionProps {
            ei,
            gj,
            m,
            j,
            cg_offset_m,
        },
        aero,
    })
}

fn s_w(wh: Option<(f64, f64)>) -> f64 {
    wh.map_or(0.0, |x| x.0)
}
fn s_h(wh: Option<(f64, f64)>) -> f64 {
    wh.map_or(0.0, |x| x.1)
}

fn validate_damping(d: &DampingSpec) -> Result<Damping, InputError> {
    Ok(match d {
        DampingSpec::None => Damping::None,
        DampingSpec::Rayleigh { a0, a1 } => Damping::Rayleigh {
            a0: non_negative(*a0, "damping.a0", "1/s")?,
            a1: non_negative(*a1, "damping.a1", "s")?,
        },
        DampingSpec::Structural { g } => Damping::Structural {
            g: non_negative(*g, "damping.g", "")?,
        },
        DampingSpec::Modal {
            zeta,
            ranges,
            default,
        } => {
            let check = |z: f64, field: &str| -> Result<f64, InputError> {
                non_negative(z, field, "")?;
                if z >= 1.0 {
                    return Err(InputError::new(
                        field,
                        format!("damping ratio must be < 1, got {z}"),
                    ));
                }
                Ok(z)
            };
            let mut per_mode = Vec::new();
            let mut rest = match default {
                Some(z) => check(*z, "damping.default")?,
                None => 0.0,
            };
            match zeta {
                Some(ZetaSpec::All(z)) => rest = check(*z, "damping.zeta")?,
                Some(ZetaSpec::PerMode(list)) => {
                    for (i, z) in list.iter().enumerate() {
                        per_mode.push(check(*z, &format!("damping.zeta[{i}]"))?);
                    }
                }
                None => {}
            }
            for (i, r) in ranges.iter().enumerate() {
                let f = format!("damping.range[{i}]");
                if r.first < 1 || r.last < r.first || r.last > 1_000_000 {
                    return Err(InputError::new(
                        format!("{f}.last"),
                        format!(
                            "mode range {}..={} is empty or reversed (modes are 1-based)",
                            r.first, r.last
                        ),
                    ));
                }
                let z = check(r.zeta, &format!("{f}.zeta"))?;
                if per_mode.len() < r.last as usize {
                    per_mode.resize(r.last as usize, f64::NAN);
                }
                for k in r.first..=r.last {
                    per_mode[k as usize - 1] = z;
                }
            }
            for z in per_mode.iter_mut() {
                if z.is_nan() {
                    *z = rest;
                }
            }
            Damping::Modal(ModalDamping { per_mode, rest })
        }
    })
}

#[cfg(test)]
mod tests {
    /// ISA densities at geopotential altitudes (U.S. Standard Atmosphere 1976, table I):
    /// 1.2250 (0 m), 0.73612 (5 km), 0.36392 (11 km), 0.088035 (20 km); to 1e-4 relative.
    #[test]
    fn isa_density_matches_the_standard_table() {
        for (h, rho) in [
            (0.0, 1.2250),
            (5000.0, 0.73612),
            (11_000.0, 0.36392),
            (20_000.0, 0.088035),
        ] {
            let got = super::isa_density(h);
            assert!((got - rho).abs() / rho < 1e-4, "{h} m: {got} vs {rho}");
        }
    }
}

#[cfg(test)]
mod damping_description_tests {
    use super::*;

    #[test]
    fn undamped_cases_say_so() {
        for d in [
            Damping::None,
            Damping::Rayleigh { a0: 0.0, a1: 0.0 },
            Damping::Structural { g: 0.0 },
            Damping::Modal(ModalDamping {
                per_mode: vec![0.0],
                rest: 0.0,
            }),
        ] {
            assert!(d.is_undamped(), "{d:?}");
            assert!(d.describe().starts_with("undamped"));
        }
        let m = Damping::Modal(ModalDamping {
            per_mode: vec![0.01, 0.02],
            rest: 0.03,
        });
        assert!(!m.is_undamped());
        assert_eq!(
            m.describe(),
            "modal damping ζ = 0.01, 0.02 in modes 1–2, 0.03 beyond"
        );
    }
}
