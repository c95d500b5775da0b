//! Eigen-sensitivities with respect to case-file values.
//!
//! Eigenvalues (λ = ω², mass-normalised φ, φᵀMφ = 1), differentiating Kφ = λMφ:
//!
//! ```text
//! ∂λᵢ/∂p = φᵢᵀ (∂K/∂p − λᵢ ∂M/∂p) φᵢ
//! ```
//!
//! Eigenvectors by Fox & Kapoor's modal expansion (AIAA J. 6, 1968), in the complete basis of
//! the dense solve (so the expansion is exact, not truncated):
//!
//! ```text
//! ∂φᵢ/∂p = Σ_{j≠i} φⱼᵀ(∂K/∂p − λᵢ ∂M/∂p)φᵢ / (λᵢ − λⱼ) · φⱼ − ½ (φᵢᵀ ∂M/∂p φᵢ) φᵢ
//! ```
//!
//! (the last term keeps φᵢᵀMφᵢ = 1). It needs distinct eigenvalues: a repeated one is refused.
//!
//! ∂K/∂p and ∂M/∂p of any case-file value (`segment.2.GJ`, `point_mass.1.mass`,
//! `support.k_v`, `segment.1.section.E`) are the central difference of the assembled matrices,
//! (K(p + h) − K(p − h)) / 2h with h = 1e-5·|p|: exact to round-off where the matrices are
//! linear in p (EI, GJ, m, j, masses, springs: relative round-off ε·|K|/(h·|∂K/∂p|) ≈ 1e-11),
//! O(h²) ≈ 1e-10 where they are not (a section's width). The derivative of the eigenpair is
//! then analytic: no eigen solve is differenced.

use faer::Mat;

use crate::assembly::{Structure, assemble};
use crate::error::{Error, InputError};
use crate::modal::{self, Modes};
use crate::model::Model;
use crate::model::overrides::{Override, apply, model_from_table};

/// Relative step of the matrix difference (see the module doc).
pub const MATRIX_STEP: f64 = 1e-5;

/// An updating parameter: a `--set` path and its bounds (±∞ without).
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub path: String,
    pub min: f64,
    pub max: f64,
}

impl Parameter {
    /// `PATH` or `PATH:MIN:MAX` (either bound may be empty: `segment.1.EI::3000`).
    pub fn parse(spec: &str) -> Result<Parameter, InputError> {
        let parts: Vec<&str> = spec.split(':').collect();
        let bound = |s: &str, default: f64| -> Result<f64, InputError> {
            if s.trim().is_empty() {
                return Ok(default);
            }
            s.trim().parse::<f64>().map_err(|_| {
                InputError::new(
                    "parameter",
                    format!("'{spec}': bound '{s}' is not a number"),
                )
                .hint("PATH[:MIN:MAX], e.g. segment.2.GJ:400:900")
            })
        };
        let (path, min, max) = match parts.as_slice() {
            [p] => (*p, f64::NEG_INFINITY, f64::INFINITY),
            [p, lo, hi] => (*p, bound(lo, f64::NEG_INFINITY)?, bound(hi, f64::INFINITY)?),
            _ => {
                return Err(InputError::new(
                    "parameter",
                    format!("'{spec}' is not PATH[:MIN:MAX]"),
                )
                .hint("e.g. segment.2.GJ or segment.2.GJ:400:900"));
            }
        };
        if path.trim().is_empty() || min.is_nan() || max.is_nan() || min >= max {
            return Err(InputError::new(
                "parameter",
                format!("'{spec}': needs a path and MIN < MAX"),
            )
            .hint("PATH[:MIN:MAX], e.g. segment.2.GJ:400:900"));
        }
        Ok(Parameter {
            path: path.trim().to_string(),
            min,
            max,
        })
    }
}

/// The case (its table and text) and the parameters: builds the model at any parameter values.
#[derive(Debug, Clone)]
pub struct Case {
    pub table: toml::Table,
    pub text: String,
    pub file: Option<std::path::PathBuf>,
    /// Edits applied first (the CLI's `--set`).
    pub sets: Vec<Override>,
    pub parameters: Vec<Parameter>,
}

/// The number at a `--set` path of a table (after `apply`'s conventions), `None` if absent.
fn number_at(table: &toml::Table, path: &str) -> Option<f64> {
    let mut v: Option<&toml::Value> = None;
    let mut here = table;
    let parts: Vec<&str> = path.split('.').collect();
    let mut i = 0;
    while i < parts.len() {
        let got = here.get(parts[i]).or_else(|| {
            here.iter()
                .find(|(k, _)| k.eq_ignore_ascii_case(parts[i]))
                .map(|(_, v)| v)
        })?;
        let got = match got {
            toml::Value::Array(a) => {
                i += 1;
                let n: usize = parts.get(i)?.parse().ok()?;
                a.get(n.checked_sub(1)?)?
            }
            g => g,
        };
        v = Some(got);
        if let toml::Value::Table(t) = got {
            here = t;
        }
        i += 1;
    }
    match v? {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(n) => Some(*n as f64),
        _ => None,
    }
}

impl Case {
    /// The parameters' values in the case (with the `--set` edits); each must be a number there.
    pub fn initial_values(&self) -> Result<Vec<f64>, Error> {
        let mut t = self.table.clone();
        for o in &self.sets {
            apply(&mut t, o)?;
        }
        self.parameters
            .iter()
            .map(|p| {
                let v = number_at(&t, &p.path).ok_or_else(|| {
                    InputError::new(
                        "parameter",
                        format!("{}: not a number given in the case", p.path),
                    )
                    .hint("an updating parameter starts from a value written in the case file (e.g. segment.2.GJ, point_mass.1.mass, support.k_v)")
                })?;
                if v == 0.0 || !v.is_finite() {
                    return Err(InputError::new(
                        "parameter",
                        format!("{}: the initial value {v} cannot scale the update", p.path),
                    )
                    .hint("parameters are updated relative to their initial value, which must be finite and non-zero")
                    .into());
                }
                if v < p.min || v > p.max {
                    return Err(InputError::new(
                        "parameter",
                        format!("{}: the initial value {v} is outside its bounds {}..{}", p.path, p.min, p.max),
                    )
                    .into());
                }
                Ok(v)
            })
            .collect()
    }

    /// The model with the parameters at `p`.
    pub fn model_at(&self, p: &[f64]) -> Result<Model, Error> {
        let mut sets = self.sets.clone();
        sets.extend(self.parameters.iter().zip(p).map(|(q, &v)| Override {
            path: q.path.clone(),
            value: v,
        }));
        model_from_table(&self.table, &self.text, self.file.as_deref(), &sets)
    }
}

/// The modes of a model and their derivatives with respect to each parameter.
pub struct Sensitivities {
    pub model: Model,
    pub structure: Structure,
    /// Every mode of the dense solve (the basis of the eigenvector derivatives).
    pub modes: Modes,
    /// ∂λᵢ/∂p_k (rad²/s² per unit of p), modes × parameters.
    pub dlambda: Mat<f64>,
    /// ∂φ/∂p_k for the requested modes: one matrix per parameter, equations × requested modes.
    pub dphi: Vec<Mat<f64>>,
}

/// Modes and sensitivities at `p` for the modes `wanted` (0-based).
pub fn sensitivities(case: &Case, p: &[f64], wanted: &[usize]) -> Result<Sensitivities, Error> {
    let model = case.model_at(p)?;
    // The eigenvector expansion needs every eigenpair of the pencil: the penalty clamp's filter
    // removes its artificial root modes, a typical section keeps 2 of its beam's modes.
    if matches!(model.support, crate::model::Support::Penalty { .. }) || model.section.is_some() {
        return Err(InputError::new(
            if model.section.is_some() { "section" } else { "support.kind" },
            "model updating needs the complete modal basis, which a penalty clamp (its artificial root modes are filtered) or a typical section (2 modes kept) does not give",
        )
        .hint("update the wing with support kind = \"clamped\" or \"springs\"")
        .into());
    }
    let s = assemble(&model);
    s.check_dense("model updating")?;
    let modes = modal::all_modes(&s)?;
    let n = modes.len();
    if let Some(&w) = wanted.iter().find(|&&w| w >= n) {
        return Err(InputError::new(
            "modes",
            format!("mode {} asked for, the model has {n}", w + 1),
        )
        .into());
    }
    let lam: Vec<f64> = modes.omega_rad_s.iter().map(|w| w * w).collect();
    let phi = modes.shapes();
    let mut dlambda = Mat::zeros(n, p.len());
    let mut dphi = Vec::with_capacity(p.len());
    for k in 0..p.len() {
        let h = MATRIX_STEP * p[k].abs();
        let (mut hi, mut lo) = (p.to_vec(), p.to_vec());
        hi[k] += h;
        lo[k] -= h;
        let (sp, sm) = (
            assemble(&case.model_at(&hi)?),
            assemble(&case.model_at(&lo)?),
        );
        if sp.len() != s.len() || sm.len() != s.len() {
            return Err(InputError::new(
                "parameter",
                format!(
                    "{}: changing it changes the model's degrees of freedom",
                    case.parameters[k].path
                ),
            )
            .hint(
                "update stiffness, mass, inertia or spring values, not mesh sizes or node numbers",
            )
            .into());
        }
        let dk = (sp.stiffness() - sm.stiffness()) * faer::Scale(1.0 / (2.0 * h));
        let dm = (sp.mass() - sm.mass()) * faer::Scale(1.0 / (2.0 * h));
        let a = phi.transpose() * &dk * phi;
        let b = phi.transpose() * &dm * phi;
        let mut d = Mat::zeros(s.len(), wanted.len());
        for (c, &i) in wanted.iter().enumerate() {
            let mut coef = vec![0.0; n];
            for j in 0..n {
                if j == i {
                    coef[j] = -0.5 * b[(i, i)];
                } else {
                    let gap = lam[i] - lam[j];
                    if gap.abs() <= 1e-10 * lam[i].abs() {
                        return Err(Error::Singular {
                            stage: "eigenvector sensitivity".into(),
                            detail: format!(
                                "modes {} and {} share an eigenvalue ({} rad/s to 1e-10): their eigenvectors have no derivative",
                                i + 1,
                                j + 1,
                                modes.omega_rad_s[i]
                            ),
                        });
                    }
                    coef[j] = (a[(j, i)] - lam[i] * b[(j, i)]) / gap;
                }
            }
            for r in 0..s.len() {
                d[(r, c)] = (0..n).map(|j| phi[(r, j)] * coef[j]).sum();
            }
        }
        for i in 0..n {
            dlambda[(i, k)] = a[(i, i)] - lam[i] * b[(i, i)];
        }
        dphi.push(d);
    }
    Ok(Sensitivities {
        model,
        structure: s,
        modes,
        dlambda,
        dphi,
    })
}
