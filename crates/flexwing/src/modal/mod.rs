//! Modal analysis: K φ = ω² M φ (paper eq. 25).
//!
//! The dense path reduces the pencil by the Cholesky factor of K (K = L Lᵀ,
//! C = L⁻¹ M L⁻ᵀ, C y = μ y with μ = 1/ω², φ = L⁻ᵀ y), which keeps the lowest modes accurate
//! where a reduction by M would lose digits (DEPENDENCIES.md, gotcha 1). Each ω² is then reported
//! as the Rayleigh quotient φᵀKφ / φᵀMφ with the original matrices.
//!
//! Conventions of a [`Modes`] value:
//! - ascending ω (rad/s);
//! - mass-normalised shapes, Φᵀ M Φ = I;
//! - sign rule: the component of largest kinetic-energy weight, |√Mᵢᵢ φᵢ|, is positive;
//! - with the paper's penalty clamp, the artificial modes that live on the penalized root DoFs
//!   (more than half their kinetic energy there) are removed and never reported.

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
    pub bending_fraction: Vec<f64>,
    /// Kinetic-energy fraction in φ; bending + torsion = 1.
    pub torsion_fraction: Vec<f64>,
    pub labels: Vec<ModeLabel>,
    /// Names by dominant family in order of frequency: `1B`, `1T`, `2B`, …
    pub names: Vec<String>,
    /// ‖Kφ − ω²Mφ‖₂ / (‖K‖∞ ‖φ‖₂) for each mode.
    pub residuals: Vec<f64>,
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
    pub fn f_hz(&self) -> Vec<f64> {
        self.omega_rad_s
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

/// How many wing modes a structure has (penalized root DoFs excluded).
pub fn available(s: &Structure) -> usize {
    s.len() - s.dofs.penalized().len()
}

/// The lowest `count` modes (all of them with `None`).
pub fn solve(s: &Structure, count: Option<usize>) -> Result<Modes, Error> {
    let n = s.len();
    let avail = available(s);
    let count = count.unwrap_or(avail);
    if count == 0 || count > avail {
        return Err(InputError::new(
            "--count",
            format!("{count} modes requested, the model has {avail} free DoFs"),
        )
        .hint(format!("ask for 1..={avail} modes or refine the mesh"))
        .into());
    }
    let (k, m) = (s.stiffness(), s.mass());
    let llt = k.llt(Side::Lower).map_err(|_| Error::NotPositiveDefinite {
        matrix: "stiffness",
        free_dofs: n,
    })?;
    m.llt(Side::Lower).map_err(|_| Error::NotPositiveDefinite {
        matrix: "mass",
        free_dofs: n,
    })?;
    let l = llt.L();
    // C = L⁻¹ M L⁻ᵀ = L⁻¹ (L⁻¹ M)ᵀ, M symmetric.
    let mut x = m.to_owned();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut c = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(c.as_mut());
    let c = Mat::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| Error::NoConvergence {
            what: "symmetric eigensolver".into(),
        })?;
    // μ ascending → ω descending: walk from the end. Only the candidates we may report.
    let pen = s.dofs.penalized();
    let ncand = (count + pen.len()).min(n);
    let mut y = Mat::<f64>::zeros(n, ncand);
    for col in 0..ncand {
        y.col_mut(col).copy_from(evd.U().col(n - 1 - col));
    }
    l.transpose().solve_upper_triangular_in_place(y.as_mut());
    let my = m * &y;
    let ky = k * &y;
    let mut cols = Vec::with_capacity(count);
    for col in 0..ncand {
        if cols.len() == count {
            break;
        }
        let phi = y.col(col);
        let t: f64 = phi.transpose() * my.col(col);
        let t_pen: f64 = pen.iter().map(|&i| phi[i] * my[(i, col)]).sum();
        if t_pen > 0.5 * t {
            continue; // an artificial mode of the penalty clamp
        }
        let omega2 = (phi.transpose() * ky.col(col)) / t;
        cols.push((omega2, col));
    }
    // The Rayleigh quotients may reorder nearly equal pairs.
    cols.sort_by(|a, b| a.0.total_cmp(&b.0));
    let kept = cols.len();
    let mut phi = Mat::from_fn(n, kept, |i, j| y[(i, cols[j].1)]);
    // Mass orthonormalisation in frequency order (Cholesky–QR, equivalent to Gram–Schmidt in
    // the M inner product): the K-reduction leaves high modes orthogonal only to ~ε·cond(K).
    let g = phi.transpose() * m * &phi;
    let g = Mat::from_fn(kept, kept, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
    let lg = g.llt(Side::Lower).map_err(|_| Error::NotPositiveDefinite {
        matrix: "modal mass",
        free_dofs: kept,
    })?;
    let mut phit = phi.transpose().to_owned();
    lg.L().solve_lower_triangular_in_place(phit.as_mut());
    phi = phit.transpose().to_owned();
    // Sign rule: the component of largest |√Mᵢᵢ φᵢ| is positive.
    for j in 0..kept {
        let pivot = (0..n)
            .max_by(|&a, &b| {
                (phi[(a, j)].abs() * m[(a, a)].sqrt())
                    .total_cmp(&(phi[(b, j)].abs() * m[(b, b)].sqrt()))
            })
            .unwrap_or(0);
        if phi[(pivot, j)] < 0.0 {
            phi.col_mut(j).iter_mut().for_each(|v| *v = -*v);
        }
    }
    let mphi = m * &phi;
    let kphi = k * &phi;
    let knorm = (0..n)
        .map(|i| (0..n).map(|j| k[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let is_t: Vec<bool> = (0..n).map(|i| s.dofs.dof_of(i).1 == Dof::Phi).collect();
    // Family energies: φ_bᵀ M_bb φ_b and φ_tᵀ M_tt φ_t (the cross terms of an offset excluded).
    let phi_b = Mat::from_fn(n, kept, |i, j| if is_t[i] { 0.0 } else { phi[(i, j)] });
    let phi_t = Mat::from_fn(n, kept, |i, j| if is_t[i] { phi[(i, j)] } else { 0.0 });
    let (mb, mt) = (m * &phi_b, m * &phi_t);
    let mut omega = Vec::with_capacity(kept);
    let (mut bf, mut tf, mut labels, mut residuals) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for j in 0..kept {
        let omega2 = phi.col(j).transpose() * kphi.col(j);
        let tb: f64 = phi_b.col(j).transpose() * mb.col(j);
        let tt: f64 = phi_t.col(j).transpose() * mt.col(j);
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
            .map(|i| (kphi[(i, j)] - omega2 * mphi[(i, j)]).powi(2))
            .sum::<f64>()
            .sqrt();
        residuals.push(r / (knorm * phi.col(j).norm_l2()));
        omega.push(omega2.max(0.0).sqrt());
    }
    let names = family_names(&bf);
    Ok(Modes {
        omega_rad_s: omega,
        shapes: phi,
        bending_fraction: bf,
        torsion_fraction: tf,
        labels,
        names,
        residuals,
    })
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

/// Modal assurance criterion MAC(a_i, b_j) = (a_iᵀ b_j)² / ((a_iᵀ a_i)(b_jᵀ b_j)) for every pair of
/// columns: 1 for parallel shapes, 0 for orthogonal ones.
pub fn mac(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    assert_eq!(a.nrows(), b.nrows(), "MAC needs shapes over the same DoFs");
    let ab = a.transpose() * b;
    let aa: Vec<f64> = (0..a.ncols()).map(|i| a.col(i).squared_norm_l2()).collect();
    let bb: Vec<f64> = (0..b.ncols()).map(|j| b.col(j).squared_norm_l2()).collect();
    Mat::from_fn(a.ncols(), b.ncols(), |i, j| {
        let d = aa[i] * bb[j];
        if d == 0.0 {
            0.0
        } else {
            ab[(i, j)] * ab[(i, j)] / d
        }
    })
}

impl Modes {
    /// The mode table (one row per mode) with units in the headers.
    pub fn table(&self) -> crate::io::Table {
        use crate::io::table::num;
        let mut t = crate::io::Table::new(&[
            "index",
            "name",
            "label",
            "omega_rad_s",
            "f_hz",
            "bending_fraction",
            "torsion_fraction",
            "residual",
        ]);
        let f = self.f_hz();
        for i in 0..self.len() {
            t.push(vec![
                (i + 1).to_string(),
                self.names[i].clone(),
                self.labels[i].as_str().into(),
                num(self.omega_rad_s[i]),
                num(f[i]),
                num(self.bending_fraction[i]),
                num(self.torsion_fraction[i]),
                format!("{:.2e}", self.residuals[i]),
            ]);
        }
        t
    }
}
