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
    fn letter(self) -> char {
        match self {
            ModeLabel::Bending => 'B',
            ModeLabel::Torsion => 'T',
            ModeLabel::Coupled => 'C',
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
    /// Family names in order of frequency: `1B`, `1T`, `2B`, … (`C` for coupled).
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
    /// The first `n` modes.
    pub fn truncate(&self, n: usize) -> Modes {
        let n = n.min(self.len());
        Modes {
            omega_rad_s: self.omega_rad_s[..n].to_vec(),
            shapes: self.shapes.subcols(0, n).to_owned(),
            bending_fraction: self.bending_fraction[..n].to_vec(),
            torsion_fraction: self.torsion_fraction[..n].to_vec(),
            labels: self.labels[..n].to_vec(),
            names: self.names[..n].to_vec(),
            residuals: self.residuals[..n].to_vec(),
        }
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
    // μ ascending → ω descending: walk from the end.
    let mut y = Mat::<f64>::zeros(n, n);
    for col in 0..n {
        y.col_mut(col).copy_from(evd.U().col(n - 1 - col));
    }
    l.transpose().solve_upper_triangular_in_place(y.as_mut());
    let ky = k * &y;
    let my = m * &y;
    let pen = s.dofs.penalized();
    let mut cols = Vec::with_capacity(count);
    for col in 0..n {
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
        cols.push((omega2, col, t));
    }
    // The Rayleigh quotients may reorder nearly equal pairs.
    cols.sort_by(|a, b| a.0.total_cmp(&b.0));
    let knorm = (0..n)
        .map(|i| (0..n).map(|j| k[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut shapes = Mat::<f64>::zeros(n, cols.len());
    let mut omega = Vec::new();
    let (mut bf, mut tf, mut labels, mut residuals) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (out, &(omega2, col, t)) in cols.iter().enumerate() {
        let scale = 1.0 / t.sqrt();
        let mut phi: Vec<f64> = (0..n).map(|i| y[(i, col)] * scale).collect();
        let pivot = (0..n)
            .max_by(|&a, &b| {
                (phi[a].abs() * m[(a, a)].sqrt()).total_cmp(&(phi[b].abs() * m[(b, b)].sqrt()))
            })
            .unwrap();
        if phi[pivot] < 0.0 {
            phi.iter_mut().for_each(|v| *v = -*v);
        }
        // Mass re-orthogonalisation against the lower (more accurate) modes: the K-reduction
        // leaves high modes orthogonal only to ~ε·cond(K); this restores Φᵀ M Φ = I.
        for prev in 0..out {
            let p = shapes.col(prev);
            let mp = m * p;
            let c: f64 = (0..n).map(|i| phi[i] * mp[i]).sum();
            phi.iter_mut().enumerate().for_each(|(i, v)| *v -= c * p[i]);
        }
        let mphi = m * faer::ColRef::from_slice(&phi);
        let t2: f64 = (0..n).map(|i| phi[i] * mphi[i]).sum();
        phi.iter_mut().for_each(|v| *v /= t2.sqrt());
        let (tb, tt) = family_energy(s, m, &phi);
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
        let r = residual(k, m, &phi, omega2);
        residuals.push(r / (knorm * norm(&phi)));
        for (i, v) in phi.iter().enumerate() {
            shapes[(i, out)] = *v;
        }
        omega.push(omega2.max(0.0).sqrt());
    }
    let names = family_names(&labels);
    Ok(Modes {
        omega_rad_s: omega,
        shapes,
        bending_fraction: bf,
        torsion_fraction: tf,
        labels,
        names,
        residuals,
    })
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn residual(k: MatRef<'_, f64>, m: MatRef<'_, f64>, phi: &[f64], omega2: f64) -> f64 {
    let n = phi.len();
    (0..n)
        .map(|i| {
            let r: f64 = (0..n)
                .map(|j| (k[(i, j)] - omega2 * m[(i, j)]) * phi[j])
                .sum();
            r * r
        })
        .sum::<f64>()
        .sqrt()
}

/// Kinetic energy (×2, per unit ω²) of the bending part and of the torsion part of a shape.
fn family_energy(s: &Structure, m: MatRef<'_, f64>, phi: &[f64]) -> (f64, f64) {
    let n = phi.len();
    let is_t: Vec<bool> = (0..n).map(|i| s.dofs.dof_of(i).1 == Dof::Phi).collect();
    let (mut tb, mut tt) = (0.0, 0.0);
    for i in 0..n {
        for j in 0..n {
            if is_t[i] == is_t[j] {
                let e = phi[i] * m[(i, j)] * phi[j];
                if is_t[i] { tt += e } else { tb += e }
            }
        }
    }
    (tb, tt)
}

fn family_names(labels: &[ModeLabel]) -> Vec<String> {
    let mut counts = [0usize; 3];
    labels
        .iter()
        .map(|l| {
            let c = &mut counts[*l as usize];
            *c += 1;
            format!("{}{}", c, l.letter())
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
