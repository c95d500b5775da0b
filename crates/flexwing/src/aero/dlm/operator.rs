//! The doublet-lattice aerodynamic operator behind the seam ([`AeroOperator`]).
//!
//! Per unit dynamic pressure q = ½ρU², the generalized aerodynamic forces of the basis (and flap)
//! coordinates h are f = q Q_hh(k) h with (NASTRAN Aeroelastic Analysis User's Guide §2.3;
//! Rodden & Johnson, MSC.Nastran Aeroelastic Analysis, 1994)
//!
//! ```text
//! Q_hh(k) = −Zₗᵀ diag(A_j) Q_jj(k) (D¹ + i (k/b_ref) D²)
//! ```
//!
//! (the minus: the kernel's normalwash is the onset flow relative to the surface,
//! w/U = −(∂z/∂x + i(ω/U) z), PanelAero's convention; [`super::aic`]),
//! Zₗ, D¹ = ∂z/∂x and D² = z the spline matrices of [`super::spline`], Q_jj the kernel's
//! Δcp-per-normalwash matrix at k/b_ref (1/m), A_j the box areas. Strip theory's sign convention
//! (aero/strip.rs: f = −A q, the solvers use K + A) makes the operator
//!
//! ```text
//! A(iω; ρ, U) = −½ρU² Q_hh(k = ω b_ref/U)         (time convention e^{iωt})
//! ```
//!
//! **Table.** Q_hh is computed once at the case's `aero.dlm.reduced_frequencies` (one kernel call
//! per k, i.e. one complex factorization per k shared by every mode; in parallel over k) and
//! interpolated between them by a natural cubic spline in k per entry (real and imaginary parts).
//! Its interpolation error is O(h⁴ max|Q''''|) inside the table (de Boor, A Practical Guide to
//! Splines, ch. IV) and O(h²) in the end intervals (the natural end condition Q'' = 0): the
//! default table's steps follow the curvature of Theodorsen-like functions (fine below k = 0.1).
//! A k outside the table is an error naming `aero.dlm.reduced_frequencies`: the solvers call
//! [`AeroOperator::try_evaluate`]; the infallible [`AeroOperator::evaluate`] clamps k to the table
//! and records a warning ([`DlmOperator::warnings`]) — never a silent extrapolation.
//!
//! **Gust column.** A vertical gust w_g (up, m/s) frozen in the flow and travelling with it,
//! its front at x_ref at t = 0, gives box j the normalwash (onset flow relative to the surface,
//! the kernel's sign: an upward gust acts as a nose-up angle of attack)
//!
//! ```text
//! w_j/U = (w_g/U) e^{−iω(x_j − x_ref)/U} = (w_g/U) e^{−i k_m (x_j − x_ref)}
//! ```
//!
//! at its 3/4-chord point x_j, with x_ref the root leading edge (the leading edge of the first
//! aerodynamic strip; strip theory's Küssner lags are referenced to the leading edge too). Its
//! generalized forces per unit w_g/U, f = q Q_hg(k) (w_g/U), are
//! `Q_hg(k) = Zₗᵀ diag(A_j) Q_jj(k) w_g(k)` ((r + flaps) × 1: the flap rows are the gust's
//! hinge moments), tabulated at the same k from the same Q_jj (the one LU per k).

use std::sync::Mutex;

use faer::{Mat, MatRef, c64};

use super::spline::Spline;
use super::surface::Surface;
use super::{Numerator, Symmetry, aic};
use crate::aero::operator::AeroOperator;
use crate::assembly::Structure;
use crate::error::{Error, InputError};
use crate::model::{
    DEFAULT_REDUCED_FREQUENCIES, DlmSettings, MAX_REDUCED_FREQUENCY, Model, RootBoundary,
};

/// Q_hh tabulated over k with its natural-cubic-spline second derivatives.
#[derive(Debug, Clone)]
pub struct DlmTable {
    /// Reduced frequencies k = ω b_ref/U, ascending from 0.
    pub k: Vec<f64>,
    /// Q_hh(k) per unit dynamic pressure, (r + flaps) × (r + flaps): rows generalized forces,
    /// columns coordinates (basis first, then flap rotations).
    pub qhh: Vec<Mat<c64>>,
    /// d²Q_hh/dk² at the nodes (natural spline).
    m2: Vec<Mat<c64>>,
}

impl DlmTable {
    /// The table of samples `qhh[i]` = Q_hh(`k[i]`) (k strictly ascending, all matrices of one
    /// shape) and its natural-spline second derivatives.
    pub fn new(k: Vec<f64>, qhh: Vec<Mat<c64>>) -> DlmTable {
        let n = k.len();
        let (rows, cols) = (qhh[0].nrows(), qhh[0].ncols());
        let zero = || Mat::<c64>::zeros(rows, cols);
        let mut m2: Vec<Mat<c64>> = (0..n).map(|_| zero()).collect();
        if n >= 3 {
            // Tridiagonal system for the interior second derivatives (Thomas algorithm; the
            // matrix is diagonally dominant): h_{i-1} M_{i-1} + 2(h_{i-1}+h_i) M_i + h_i M_{i+1}
            // = 6 (Δ_i − Δ_{i-1}).
            let h: Vec<f64> = k.windows(2).map(|w| w[1] - w[0]).collect();
            let mut cp = vec![0.0; n];
            let mut dp: Vec<Mat<c64>> = (0..n).map(|_| zero()).collect();
            for i in 1..n - 1 {
                let a = h[i - 1];
                let b = 2.0 * (h[i - 1] + h[i]);
                let c = h[i];
                let denom = b - a * cp[i - 1];
                cp[i] = c / denom;
                let rhs = Mat::from_fn(rows, cols, |r, s| {
                    ((qhh[i + 1][(r, s)] - qhh[i][(r, s)]) / h[i]
                        - (qhh[i][(r, s)] - qhh[i - 1][(r, s)]) / h[i - 1])
                        * 6.0
                });
                dp[i] = Mat::from_fn(rows, cols, |r, s| {
                    (rhs[(r, s)] - dp[i - 1][(r, s)] * a) / denom
                });
            }
            for i in (1..n - 1).rev() {
                m2[i] = Mat::from_fn(rows, cols, |r, s| dp[i][(r, s)] - m2[i + 1][(r, s)] * cp[i]);
            }
        }
        DlmTable { k, qhh, m2 }
    }

    /// Q_hh at k (spline), or an error when k is outside the table.
    pub fn at(&self, k: f64) -> Result<Mat<c64>, Error> {
        let (lo, hi) = (self.k[0], self.k[self.k.len() - 1]);
        let tol = 1e-12 * hi.max(1.0);
        if !(k >= lo - tol && k <= hi + tol) {
            return Err(InputError::new(
                "aero.dlm.reduced_frequencies",
                format!("k = {k:.6} is outside the tabulated {lo}..={hi} (no extrapolation)"),
            )
            .hint(format!(
                "extend reduced_frequencies past {k:.3}, or raise the sweep's lowest speed / use \
                 fewer modes (k = ω b_ref/U)"
            ))
            .into());
        }
        Ok(self.clamped(k))
    }

    /// dQ_hh/dk of the spline at k (clamped to the table like [`Self::clamped`]): with
    /// b = (k − k_i)/h, a = 1 − b, the derivative of
    /// a y_i + b y_{i+1} + (a³ − a)h²/6 M_i + (b³ − b)h²/6 M_{i+1} is
    /// (y_{i+1} − y_i)/h + ((3b² − 1) M_{i+1} − (3a² − 1) M_i) h/6 (Press et al., Numerical
    /// Recipes, eq. 3.3.5): exact for the interpolant the solvers use.
    fn slope_clamped(&self, k: f64) -> Mat<c64> {
        let n = self.k.len();
        let (rows, cols) = (self.qhh[0].nrows(), self.qhh[0].ncols());
        if n == 1 {
            return Mat::zeros(rows, cols);
        }
        let k = k.clamp(self.k[0], self.k[n - 1]);
        let i = self.k.partition_point(|&x| x <= k).clamp(1, n - 1) - 1;
        let h = self.k[i + 1] - self.k[i];
        let b = (k - self.k[i]) / h;
        let a = 1.0 - b;
        let (ca, cb) = (
            -(3.0 * a * a - 1.0) * h / 6.0,
            (3.0 * b * b - 1.0) * h / 6.0,
        );
        let (y0, y1, m0, m1) = (&self.qhh[i], &self.qhh[i + 1], &self.m2[i], &self.m2[i + 1]);
        Mat::from_fn(rows, cols, |r, s| {
            (y1[(r, s)] - y0[(r, s)]) / h + m0[(r, s)] * ca + m1[(r, s)] * cb
        })
    }

    fn clamped(&self, k: f64) -> Mat<c64> {
        let n = self.k.len();
        if n == 1 {
            return self.qhh[0].clone();
        }
        let k = k.clamp(self.k[0], self.k[n - 1]);
        let i = self.k.partition_point(|&x| x <= k).clamp(1, n - 1) - 1;
        let h = self.k[i + 1] - self.k[i];
        let b = (k - self.k[i]) / h;
        let a = 1.0 - b;
        let (ca, cb) = ((a * a * a - a) * h * h / 6.0, (b * b * b - b) * h * h / 6.0);
        let (y0, y1, m0, m1) = (&self.qhh[i], &self.qhh[i + 1], &self.m2[i], &self.m2[i + 1]);
        Mat::from_fn(y0.nrows(), y0.ncols(), |r, s| {
            y0[(r, s)] * a + y1[(r, s)] * b + m0[(r, s)] * ca + m1[(r, s)] * cb
        })
    }
}

/// Relative agreement between the kernel and the spline at every midpoint of an automatic
/// table, each entry on its own row's and column's scale (`midpoint_error`). The midpoint
/// test measures the table without the midpoint; the table with it is O(2⁻⁴) closer inside
/// (cubic spline, O(h⁴)). Measured (tests/dlm_lattice.rs): the Goland lattice (8 × 30 boxes,
/// 10 modes, k to 32.3) takes 133 points and its flutter speed is a dense explicit table's
/// (527 points) within 1.3e-7; a typical section on a 10 × 10 lattice, 79 points, 4e-8.
pub const AUTO_TABLE_TOLERANCE: f64 = 1e-5;

/// Most reduced frequencies of an automatic table (one kernel factorization each).
pub const AUTO_TABLE_MAX_POINTS: usize = 400;

/// How the table's reduced frequencies were chosen, and how well it interpolates.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TableReport {
    /// `true`: tabulated to cover the analysis (no `aero.dlm.reduced_frequencies` in the case);
    /// `false`: the case's list.
    pub automatic: bool,
    /// Reduced frequencies in the table.
    pub size: usize,
    /// Its last k (k = ω b_ref/U).
    pub k_max: f64,
    /// The k the analysis needs (ω_max b_ref/U_min with margin), when it said.
    pub k_needed: Option<f64>,
    /// The midpoint tolerance aimed at (automatic tables).
    pub tolerance: Option<f64>,
    /// The largest midpoint disagreement of the last refinement pass, relative to max|Q_hh| at
    /// the midpoint (automatic tables).
    pub max_midpoint_error: Option<f64>,
}

/// The doublet-lattice operator of a wing in a basis, at one Mach number.
pub struct DlmOperator {
    pub table: DlmTable,
    /// How the table was chosen ([`TableReport`]).
    pub table_report: TableReport,
    pub surface: Surface,
    /// Q_hg(k) per unit dynamic pressure and unit w_g/U at the table's k ((r + flaps) × 1 each,
    /// rows as Q_hh's): the gust column (module documentation).
    pub gust: Vec<Mat<c64>>,
    /// x_ref of the gust's phase (m, box frame): the root leading edge.
    pub gust_x_ref_m: f64,
    b_ref_m: f64,
    mach: f64,
    basis_dim: usize,
    warnings: Mutex<Vec<String>>,
}

impl DlmOperator {
    /// Builds the surface, the spline in the basis `t` (n × r) and the Q_hh table at the case's
    /// reduced frequencies (the default list when it gives none). b_ref is the first
    /// aerodynamic segment's semichord, as strip theory's.
    pub fn new(
        model: &Model,
        s: &Structure,
        t: MatRef<'_, f64>,
        settings: &DlmSettings,
        mach: f64,
    ) -> Result<DlmOperator, Error> {
        Self::covering(model, s, t, settings, mach, None)
    }

    /// [`DlmOperator::new`] for an analysis that needs reduced frequencies up to `k_needed`:
    /// without `aero.dlm.reduced_frequencies` in the case, the table covers 0..=k_needed (at
    /// least the default list's 0..=2) and is refined, interval by interval, until Q_hh at every
    /// midpoint agrees with the spline within [`AUTO_TABLE_TOLERANCE`] of max|Q_hh| there
    /// ([`TableReport`]); a case's own list is used as it is.
    pub fn covering(
        model: &Model,
        s: &Structure,
        t: MatRef<'_, f64>,
        settings: &DlmSettings,
        mach: f64,
        k_needed: Option<f64>,
    ) -> Result<DlmOperator, Error> {
        use rayon::prelude::*;
        let surface = Surface::new(model, settings)?;
        let b_ref_m = model
            .segments
            .iter()
            .find_map(|g| g.aero)
            .expect("Surface::new checked the aerodynamic segments")
            .semichord_m();
        let spline = Spline::new(model, s, &surface, t);
        let symmetry = match settings.root {
            RootBoundary::Wall => Symmetry::Wall,
            RootBoundary::Free => Symmetry::Free,
        };
        let x_ref = surface.boxes[0].corners[0][0];
        let at = |ks: &[f64]| -> Result<Vec<Samples>, Error> {
            ks.par_iter()
                .map(|&k| {
                    let q = aic(
                        &surface.boxes,
                        mach,
                        k / b_ref_m,
                        symmetry,
                        Numerator::Quartic,
                    )?;
                    Ok((
                        generalize(&spline, &q, k / b_ref_m),
                        gust_column(&spline, &surface, &q, k / b_ref_m, x_ref),
                    ))
                })
                .collect()
        };
        let automatic = settings.automatic_table && k_needed.is_some();
        let mut table_warnings = Vec::new();
        let (ks, tables, max_midpoint_error) = if automatic {
            let wanted = k_needed.unwrap_or(0.0).max(0.0);
            let k_top = wanted.min(MAX_REDUCED_FREQUENCY);
            if wanted > k_top {
                table_warnings.push(format!(
                    "the analysis reaches k = {wanted:.3}, beyond the automatic doublet-lattice table's limit k = {MAX_REDUCED_FREQUENCY}: raise the lowest speed or use fewer modes (k = ω b_ref/U)"
                ));
            }
            let (ks, tables, err) = refine_table(seed_table(k_top), &at)?;
            if err.is_nan() || err > AUTO_TABLE_TOLERANCE {
                table_warnings.push(format!(
                    "the automatic doublet-lattice table stopped at {} reduced frequencies with the spline {err:.2e} off the kernel at a midpoint (aimed at {AUTO_TABLE_TOLERANCE:.0e}): its interpolation error is of that order",
                    ks.len()
                ));
            }
            (ks, tables, err.is_finite().then_some(err))
        } else {
            let ks = settings.reduced_frequencies.clone();
            let tables = at(&ks)?;
            (ks, tables, None)
        };
        let (qhh, gust): (Vec<_>, Vec<_>) = tables.into_iter().unzip();
        let table_report = TableReport {
            automatic,
            size: ks.len(),
            k_max: ks[ks.len() - 1],
            k_needed,
            tolerance: automatic.then_some(AUTO_TABLE_TOLERANCE),
            max_midpoint_error,
        };
        Ok(DlmOperator {
            table_report,
            table: DlmTable::new(ks, qhh),
            surface,
            gust,
            gust_x_ref_m: x_ref,
            b_ref_m,
            mach,
            basis_dim: t.ncols(),
            warnings: Mutex::new(table_warnings),
        })
    }

    /// Q_hh(k) per unit dynamic pressure, basis and flap coordinates ((r + flaps)²).
    pub fn qhh(&self, k: f64) -> Result<Mat<c64>, Error> {
        self.table.at(k)
    }

    /// Q_hh at k clamped to the table, recording a warning ([`Self::warnings`]) when it was
    /// outside: the infallible path of [`AeroOperator::evaluate`].
    pub fn qhh_clamped(&self, k: f64) -> Mat<c64> {
        if let Err(e) = self.table.at(k)
            && let Ok(mut w) = self.warnings.lock()
            && w.len() < 100
        {
            w.push(format!("{e} (clamped to the table's end)"));
        }
        self.table.clamped(k)
    }

    /// Warnings of the infallible [`AeroOperator::evaluate`] (k clamped to the table).
    pub fn warnings(&self) -> Vec<String> {
        self.warnings.lock().map(|w| w.clone()).unwrap_or_default()
    }

    /// The reduced frequency k = ω b_ref/U (∞ at U = 0, where −½ρU² Q is zero anyway).
    pub(crate) fn k_of(&self, speed_m_s: f64, omega_rad_s: f64) -> f64 {
        if speed_m_s > 0.0 {
            omega_rad_s * self.b_ref_m / speed_m_s
        } else {
            f64::INFINITY
        }
    }

    /// −q Q_hh restricted to the basis block.
    fn operator(&self, rho: f64, u: f64, q: &Mat<c64>) -> Mat<c64> {
        let r = self.basis_dim;
        let qd = 0.5 * rho * u * u;
        Mat::from_fn(r, r, |i, j| q[(i, j)] * (-qd))
    }
}

/// The disagreement of the spline `spline` with the kernel's `q` at one k: each entry judged on
/// its own row's and column's scale √(rᵢ cⱼ) (rᵢ, cⱼ the largest |Q| of row i and column j),
/// so a high mode's small generalized forces are held to the same relative accuracy as the
/// first bending mode's large ones.
fn midpoint_error(q: &Mat<c64>, spline: &Mat<c64>) -> f64 {
    let (m, n) = (q.nrows(), q.ncols());
    let row: Vec<f64> = (0..m)
        .map(|i| (0..n).map(|j| q[(i, j)].norm()).fold(0.0, f64::max))
        .collect();
    let col: Vec<f64> = (0..n)
        .map(|j| (0..m).map(|i| q[(i, j)].norm()).fold(0.0, f64::max))
        .collect();
    let mut worst = 0.0f64;
    for i in 0..m {
        for j in 0..n {
            let scale = (row[i] * col[j]).sqrt();
            if scale > 0.0 {
                worst = worst.max((q[(i, j)] - spline[(i, j)]).norm() / scale);
            }
        }
    }
    worst
}

/// Q_hh and Q_hg at one reduced frequency.
type Samples = (Mat<c64>, Mat<c64>);

/// The kernel's [`Samples`] at a list of reduced frequencies.
type KernelAt<'a> = dyn Fn(&[f64]) -> Result<Vec<Samples>, Error> + 'a;

/// The first grid of an automatic table reaching `k_top`: the default list (its steps follow
/// the curvature of Theodorsen-like functions, fine below k = 0.1), then steps of ×1.5 up to
/// k_top (the refinement adds what the curvature needs).
fn seed_table(k_top: f64) -> Vec<f64> {
    let mut ks = DEFAULT_REDUCED_FREQUENCIES.to_vec();
    let mut k = ks[ks.len() - 1];
    while k < k_top {
        k = (1.5 * k).min(k_top);
        ks.push(k);
    }
    ks
}

/// Refines the table `ks` (with its kernel values from `at`) until the spline of the table
/// without each interval's midpoint agrees with the kernel there within
/// [`AUTO_TABLE_TOLERANCE`] of max|Q_hh| at that k, adding every midpoint that does not; at most
/// [`AUTO_TABLE_MAX_POINTS`] points. Returns the table and the largest disagreement of the last
/// pass (over the intervals it tested).
fn refine_table(
    mut ks: Vec<f64>,
    at: &KernelAt<'_>,
) -> Result<(Vec<f64>, Vec<Samples>, f64), Error> {
    let mut vals = at(&ks)?;
    // Intervals to test: all at first, then the halves of those that failed.
    let mut open: Vec<f64> = ks.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let mut worst = f64::NAN;
    while !open.is_empty() && ks.len() + open.len() <= AUTO_TABLE_MAX_POINTS {
        let table = DlmTable::new(ks.clone(), vals.iter().map(|v| v.0.clone()).collect());
        let mids = at(&open)?;
        worst = 0.0f64;
        let mut next = Vec::new();
        for (&k, v) in open.iter().zip(mids) {
            let err = midpoint_error(&v.0, &table.clamped(k));
            worst = worst.max(err);
            let i = ks.partition_point(|&x| x < k);
            if err > AUTO_TABLE_TOLERANCE {
                let (lo, hi) = (ks[i - 1], ks[i]);
                next.push(0.5 * (lo + k));
                next.push(0.5 * (k + hi));
            }
            ks.insert(i, k);
            vals.insert(i, v);
        }
        open = next;
    }
    Ok((ks, vals, worst))
}

/// Q_hh = Zₗᵀ diag(A) Q w for one kernel matrix Q at k_m = ω/U (1/m), the kernel's normalwash
/// w/U = −(D¹ + i k_m D²) (onset flow relative to the surface).
fn generalize(sp: &Spline, q: &Mat<c64>, k_m: f64) -> Mat<c64> {
    let (nb, nc) = (sp.z_colloc.nrows(), sp.z_colloc.ncols());
    let w = Mat::from_fn(nb, nc, |j, c| {
        -c64::new(sp.slope_colloc[(j, c)], k_m * sp.z_colloc[(j, c)])
    });
    let dcp = q * &w;
    let fl = Mat::from_fn(nc, nb, |c, j| {
        c64::new(sp.z_load[(j, c)] * sp.area_m2[j], 0.0)
    });
    &fl * &dcp
}

/// Q_hg = Zₗᵀ diag(A) Q w_g for one kernel matrix Q at k_m = ω/U (1/m): the gust's normalwash
/// w_j/U = e^{−i k_m (x_j − x_ref)} per unit w_g/U at the collocation points.
fn gust_column(sp: &Spline, surface: &Surface, q: &Mat<c64>, k_m: f64, x_ref: f64) -> Mat<c64> {
    let nb = surface.len();
    let w = Mat::from_fn(nb, 1, |j, _| {
        let x = surface.boxes[j].collocation_point()[0];
        c64::cis(-k_m * (x - x_ref))
    });
    let dcp = q * &w;
    let nc = sp.z_load.ncols();
    let fl = Mat::from_fn(nc, nb, |c, j| {
        c64::new(sp.z_load[(j, c)] * sp.area_m2[j], 0.0)
    });
    &fl * &dcp
}

impl AeroOperator for DlmOperator {
    fn theory_name(&self) -> String {
        "dlm".into()
    }
    fn dim(&self) -> usize {
        self.basis_dim
    }
    fn b_ref_m(&self) -> f64 {
        self.b_ref_m
    }
    fn mach(&self) -> f64 {
        self.mach
    }
    fn try_evaluate(
        &self,
        rho_kg_m3: f64,
        speed_m_s: f64,
        omega_rad_s: f64,
    ) -> Result<Mat<c64>, Error> {
        let q = self.table.at(self.k_of(speed_m_s, omega_rad_s))?;
        Ok(self.operator(rho_kg_m3, speed_m_s, &q))
    }
    fn evaluate(&self, rho_kg_m3: f64, speed_m_s: f64, omega_rad_s: f64) -> Mat<c64> {
        let q = self.qhh_clamped(self.k_of(speed_m_s, omega_rad_s));
        self.operator(rho_kg_m3, speed_m_s, &q)
    }
    /// −q Q_hh(k) and its slope −q dQ_hh/dk · b_ref/U (k = ω b_ref/U), from the spline.
    fn try_evaluate_with_slope(
        &self,
        rho_kg_m3: f64,
        speed_m_s: f64,
        omega_rad_s: f64,
    ) -> Result<(Mat<c64>, Mat<c64>), Error> {
        let k = self.k_of(speed_m_s, omega_rad_s);
        let q = self.table.at(k)?;
        let dq = self.table.slope_clamped(k);
        let dk_domega = self.b_ref_m / speed_m_s;
        let slope = Mat::from_fn(dq.nrows(), dq.ncols(), |i, j| dq[(i, j)] * dk_domega);
        Ok((
            self.operator(rho_kg_m3, speed_m_s, &q),
            self.operator(rho_kg_m3, speed_m_s, &slope),
        ))
    }
    fn k_range(&self) -> Option<(f64, f64)> {
        let k = &self.table.k;
        Some((k[0], k[k.len() - 1]))
    }
    fn static_stiffness_per_rho_u2(&self) -> Mat<f64> {
        // −½ Re Q_hh(0): the table starts at k = 0 (validated).
        let q = &self.table.qhh[0];
        let r = self.basis_dim;
        Mat::from_fn(r, r, |i, j| -0.5 * q[(i, j)].re)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spline's dQ/dk against a central difference of the spline itself (inside intervals
    /// and at the table's ends), on a table of Theodorsen-like entries.
    #[test]
    fn spline_slope_is_the_derivative_of_the_spline() {
        let ks = vec![0.0, 0.05, 0.1, 0.3, 0.6, 1.0, 2.0];
        let f = |k: f64, r: usize, s: usize| {
            let c = crate::aero::theodorsen(k);
            c * (1.0 + r as f64) + c64::new(k * k * s as f64, -k)
        };
        let qhh = ks
            .iter()
            .map(|&k| Mat::from_fn(2, 3, |r, s| f(k, r, s)))
            .collect();
        let t = DlmTable::new(ks, qhh);
        for k in [0.0_f64, 0.02, 0.07, 0.2, 0.45, 0.99, 1.5, 2.0] {
            let h = 1e-6_f64;
            let (lo, hi) = ((k - h).max(0.0), (k + h).min(2.0));
            let (a, b) = (t.clamped(lo), t.clamped(hi));
            let d = t.slope_clamped(k);
            for r in 0..2 {
                for s in 0..3 {
                    let fd = (b[(r, s)] - a[(r, s)]) / (hi - lo);
                    // One-sided at the ends: error h·|Q″|/2 (natural spline: Q″ = 0 there).
                    assert!(
                        (fd - d[(r, s)]).norm() < 1e-6 * (1.0 + d[(r, s)].norm()),
                        "k = {k} [{r},{s}]: {} vs {fd}",
                        d[(r, s)]
                    );
                }
            }
        }
    }
}
