//! Test–analysis correlation: measured (ground-vibration test) modes against the model's, and
//! model updating.
//!
//! Geometry. A test point sits in the wing frame: y spanwise from the root (the model's x),
//! x aft of the elastic axis, z up. It measures the translation along +z,
//!
//! ```text
//! z(y, x) = v(y) − x·φ(y)
//! ```
//!
//! (a nose-up twist φ lifts the leading edge, x < 0). v is interpolated inside its element by
//! the element's own Hermite cubics in (v, θ) and φ linearly (crate::element's shape functions),
//! so a point between nodes sees exactly the FE displacement field: the shapes at the points
//! are `T Φ` with the observation matrix `T` of [`observation`].
//!
//! Comparison. The modal assurance criterion of a test shape t and a model shape m over the
//! points where t was measured, MAC = (tᵀm)² / (tᵀt · mᵀm) (Allemang & Brown 1982), pairs the
//! modes ([`pair`]: the largest remaining MAC first, each mode used once, none below a
//! threshold); COMAC per point (Lieven & Ewins 1988) says where the pairs disagree
//! ([`comac`]).
//!
//! Submodules: [`sensitivity`] (eigenvalue and eigenvector derivatives with respect to case-file
//! values), [`update`] (Levenberg–Marquardt model updating), [`case_edit`] (the updated values
//! written into the case file's own text).

pub mod case_edit;
pub mod sensitivity;
pub mod update;

use faer::Mat;
use serde::Serialize;

use crate::assembly::{Dof, DofMap};
use crate::error::{Error, InputError};
use crate::modal::Modes;
use crate::model::Model;

/// A measurement point in the wing frame (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TestPoint {
    /// The point's label (the UFF node number; 1.. for CSV files and default points).
    pub label: i64,
    /// Spanwise from the root (m).
    pub y_m: f64,
    /// Aft of the elastic axis (m).
    pub x_m: f64,
}

/// One measured mode: its frequency and its z translations at the points (`NaN` where this mode
/// was not measured).
#[derive(Debug, Clone, PartialEq)]
pub struct TestMode {
    pub f_hz: f64,
    pub shape: Vec<f64>,
}

/// Measured modes at a set of points, as read from a UFF or CSV file.
#[derive(Debug, Clone, PartialEq)]
pub struct TestModes {
    pub points: Vec<TestPoint>,
    pub modes: Vec<TestMode>,
    /// What the reader had to tell (complex modes made real, datasets or points left out).
    pub warnings: Vec<String>,
}

impl TestModes {
    /// Whether point `k` was measured in mode `i`.
    pub fn measured(&self, i: usize, k: usize) -> bool {
        self.modes[i].shape[k].is_finite()
    }
}

/// The points a model is observed at by default: the leading and trailing edge at every node of
/// a segment with a chord (x = −e·c and (1 − e)·c, e the elastic axis as a fraction of the chord
/// from the leading edge), the elastic axis (x = 0) at the other nodes. A node between two
/// segments takes the outer one's chord when it has one; labels count from 1.
pub fn default_points(model: &Model) -> Vec<TestPoint> {
    let mut chord_at: Vec<Option<(f64, f64)>> = vec![None; model.node_count()];
    let mut node = 0;
    for s in &model.segments {
        for k in node..=node + s.elements {
            if let Some(a) = s.aero
                && let Some(c) = chord_at.get_mut(k)
            {
                *c = Some((
                    -a.elastic_axis * a.chord_m,
                    (1.0 - a.elastic_axis) * a.chord_m,
                ));
            }
        }
        node += s.elements;
    }
    let mut out = Vec::new();
    for (k, &y) in model.node_x_m.iter().enumerate() {
        let xs: Vec<f64> = match chord_at[k] {
            Some((le, te)) => vec![le, te],
            None => vec![0.0],
        };
        for x in xs {
            out.push(TestPoint {
                label: out.len() as i64 + 1,
                y_m: y,
                x_m: x,
            });
        }
    }
    out
}

/// The observation matrix T (points × equations): row k gives point k's z from the DoF vector,
/// by the element shape functions (module doc). A point off the span is refused.
pub fn observation(model: &Model, dofs: &DofMap, points: &[TestPoint]) -> Result<Mat<f64>, Error> {
    let x = &model.node_x_m;
    let span = model.span_m();
    // Points within round-off of the tip belong to the span (a file's printed coordinates).
    let slack = 1e-9 * span.max(1e-300);
    let mut t = Mat::zeros(points.len(), dofs.len());
    for (k, p) in points.iter().enumerate() {
        if !(p.y_m.is_finite() && p.x_m.is_finite()) || p.y_m < -slack || p.y_m > span + slack {
            return Err(InputError::new(
                "points",
                format!(
                    "point {} at y = {} m, x = {} m is off the wing's span 0..{span} m",
                    p.label, p.y_m, p.x_m
                ),
            )
            .hint("test points are in the wing frame: y spanwise from the root, x aft of the elastic axis, z up")
            .into());
        }
        let y = p.y_m.clamp(0.0, span);
        // The element holding y: the last node at or before it (the tip's element for y = span).
        let e = x
            .partition_point(|&xi| xi <= y)
            .saturating_sub(1)
            .min(x.len() - 2);
        let l = x[e + 1] - x[e];
        let xi = ((y - x[e]) / l).clamp(0.0, 1.0);
        let (x2, x3) = (xi * xi, xi * xi * xi);
        let n = [
            (e, Dof::V, 1.0 - 3.0 * x2 + 2.0 * x3),
            (e, Dof::Theta, l * (xi - 2.0 * x2 + x3)),
            (e + 1, Dof::V, 3.0 * x2 - 2.0 * x3),
            (e + 1, Dof::Theta, l * (x3 - x2)),
            (e, Dof::Phi, -p.x_m * (1.0 - xi)),
            (e + 1, Dof::Phi, -p.x_m * xi),
        ];
        for (node, dof, w) in n {
            if let Some(q) = dofs.eq(node, dof) {
                t[(k, q)] += w;
            }
        }
    }
    Ok(t)
}

/// The model's mode shapes at the points: T Φ (points × modes).
pub fn shapes_at(t: &Mat<f64>, modes: &Modes) -> Mat<f64> {
    t * modes.shapes()
}

/// MAC between test mode `i` (over its measured points) and a model shape at the points.
pub fn mac_masked(test: &[f64], model: &[f64]) -> f64 {
    let (mut tm, mut tt, mut mm) = (0.0, 0.0, 0.0);
    for (a, b) in test.iter().zip(model) {
        if a.is_finite() {
            tm += a * b;
            tt += a * a;
            mm += b * b;
        }
    }
    if tt == 0.0 || mm == 0.0 {
        0.0
    } else {
        tm * tm / (tt * mm)
    }
}

/// The MAC matrix, test modes × model modes (`psi` = model shapes at the points).
pub fn mac_matrix(test: &TestModes, psi: &Mat<f64>) -> Vec<Vec<f64>> {
    let cols: Vec<Vec<f64>> = (0..psi.ncols())
        .map(|j| (0..psi.nrows()).map(|k| psi[(k, j)]).collect())
        .collect();
    test.modes
        .iter()
        .map(|t| cols.iter().map(|m| mac_masked(&t.shape, m)).collect())
        .collect()
}

/// One test mode paired with one model mode (0-based indices).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    pub test: usize,
    pub model: usize,
    pub mac: f64,
}

/// Pairs test and model modes: the largest remaining MAC first, each mode used at most once, no
/// pair below `mac_min` (those test modes stay unpaired). Returns the pairs in test order.
pub fn pair(mac: &[Vec<f64>], mac_min: f64) -> Vec<Pair> {
    let mut cand: Vec<Pair> = Vec::new();
    for (i, row) in mac.iter().enumerate() {
        for (j, &m) in row.iter().enumerate() {
            if m >= mac_min {
                cand.push(Pair {
                    test: i,
                    model: j,
                    mac: m,
                });
            }
        }
    }
    // Ties by the lower indices, so the pairing does not depend on the sort's stability.
    cand.sort_by(|a, b| {
        b.mac
            .total_cmp(&a.mac)
            .then(a.test.cmp(&b.test))
            .then(a.model.cmp(&b.model))
    });
    let (mut used_t, mut used_m) = (vec![false; mac.len()], Vec::<usize>::new());
    let mut out = Vec::new();
    for c in cand {
        if !used_t[c.test] && !used_m.contains(&c.model) {
            used_t[c.test] = true;
            used_m.push(c.model);
            out.push(c);
        }
    }
    out.sort_by_key(|p| p.test);
    out
}

/// Modal scale factor: the a minimising ‖a·m − t‖ over the measured points, (tᵀm)/(mᵀm).
pub fn scale_factor(test: &[f64], model: &[f64]) -> f64 {
    let (mut tm, mut mm) = (0.0, 0.0);
    for (a, b) in test.iter().zip(model) {
        if a.is_finite() {
            tm += a * b;
            mm += b * b;
        }
    }
    if mm == 0.0 { 0.0 } else { tm / mm }
}

/// COMAC of each point over the pairs: with each model shape scaled onto its test shape by the
/// modal scale factor (m̂ = a·m, so signs and scales agree),
/// COMAC_k = (Σ_pairs t_k m̂_k)² / (Σ t_k² · Σ m̂_k²), 1 where every pair agrees at the point
/// to a common factor. The signed sum (Lieven & Ewins use |t_k m̂_k|) also sees a point that
/// is reversed in some modes and not in others (a sensor turned between runs); a sensor
/// reversed in every mode leaves COMAC at 1 and shows in the MAC instead. `NaN` for a point measured in no paired mode, or at rest in every pair of test
/// and model (a clamped root).
pub fn comac(test: &TestModes, psi: &Mat<f64>, pairs: &[Pair]) -> Vec<f64> {
    let col = |j: usize| -> Vec<f64> { (0..psi.nrows()).map(|k| psi[(k, j)]).collect() };
    let scaled: Vec<(usize, Vec<f64>)> = pairs
        .iter()
        .map(|p| {
            let m = col(p.model);
            let a = scale_factor(&test.modes[p.test].shape, &m);
            (p.test, m.iter().map(|x| a * x).collect())
        })
        .collect();
    (0..test.points.len())
        .map(|k| {
            let (mut tm, mut tt, mut mm, mut any) = (0.0, 0.0, 0.0, false);
            for (i, m) in &scaled {
                let t = test.modes[*i].shape[k];
                if t.is_finite() {
                    any = true;
                    tm += t * m[k];
                    tt += t * t;
                    mm += m[k] * m[k];
                }
            }
            if !any || (tt == 0.0 && mm == 0.0) {
                // Not measured, or at rest in test and model (a clamped root): no evidence.
                f64::NAN
            } else if tt * mm == 0.0 {
                0.0
            } else {
                tm * tm / (tt * mm)
            }
        })
        .collect()
}

/// How many model modes to compare with `n_test` measured ones: twice as many and at least six
/// more (a test misses modes, and the model's order may differ), at most all there are.
pub fn model_mode_count(n_test: usize, available: usize) -> usize {
    (2 * n_test).max(n_test + 6).min(available)
}

/// A correlation's pair, in the units and numbering of the outputs (modes from 1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairReport {
    pub test: usize,
    pub model: usize,
    pub model_name: String,
    pub f_test_hz: f64,
    pub f_model_hz: f64,
    /// (f_model − f_test) / f_test.
    pub f_error: f64,
    pub mac: f64,
}

/// COMAC of one test point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointReport {
    pub label: i64,
    pub y_m: f64,
    pub x_m: f64,
    pub comac: f64,
}

/// A test mode without a partner, and its best MAC (the threshold it missed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Unpaired {
    pub test: usize,
    pub f_test_hz: f64,
    pub best_model: Option<usize>,
    pub best_mac: f64,
}

/// Test against model modes: the MAC matrix, the pairs, COMAC.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Correlation {
    pub mac_min: f64,
    pub test_f_hz: Vec<f64>,
    pub model_f_hz: Vec<f64>,
    pub model_names: Vec<String>,
    /// Test modes (rows) × model modes (columns).
    pub mac: Vec<Vec<f64>>,
    pub pairs: Vec<PairReport>,
    pub unpaired: Vec<Unpaired>,
    pub points: Vec<PointReport>,
    pub warnings: Vec<String>,
}

/// Correlates measured modes with the model's modes (`modes`, observed at the test points
/// through `t`).
pub fn correlate(test: &TestModes, modes: &Modes, t: &Mat<f64>, mac_min: f64) -> Correlation {
    let psi = shapes_at(t, modes);
    let mac = mac_matrix(test, &psi);
    let pairs = pair(&mac, mac_min);
    let model_f_hz = modes.f_hz();
    let co = comac(test, &psi, &pairs);
    let mut warnings = test.warnings.clone();
    let unpaired: Vec<Unpaired> = (0..test.modes.len())
        .filter(|i| !pairs.iter().any(|p| p.test == *i))
        .map(|i| {
            let best = mac[i].iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1));
            Unpaired {
                test: i + 1,
                f_test_hz: test.modes[i].f_hz,
                best_model: best.map(|b| b.0 + 1),
                best_mac: best.map_or(0.0, |b| *b.1),
            }
        })
        .collect();
    for u in &unpaired {
        warnings.push(format!(
            "test mode {} ({:.4} Hz) is unpaired: its best MAC is {:.3} (model mode {}), below {mac_min}",
            u.test,
            u.f_test_hz,
            u.best_mac,
            u.best_model.map_or("-".into(), |m| m.to_string())
        ));
    }
    Correlation {
        mac_min,
        test_f_hz: test.modes.iter().map(|m| m.f_hz).collect(),
        model_names: modes.names.clone(),
        mac,
        pairs: pairs
            .iter()
            .map(|p| PairReport {
                test: p.test + 1,
                model: p.model + 1,
                model_name: modes.names[p.model].clone(),
                f_test_hz: test.modes[p.test].f_hz,
                f_model_hz: model_f_hz[p.model],
                f_error: model_f_hz[p.model] / test.modes[p.test].f_hz - 1.0,
                mac: p.mac,
            })
            .collect(),
        model_f_hz,
        unpaired,
        points: test
            .points
            .iter()
            .zip(&co)
            .map(|(p, &c)| PointReport {
                label: p.label,
                y_m: p.y_m,
                x_m: p.x_m,
                comac: c,
            })
            .collect(),
        warnings,
    }
}

/// Checks a pairing threshold: a MAC lies in [0, 1].
pub fn check_mac_min(mac_min: f64) -> Result<(), InputError> {
    if (0.0..=1.0).contains(&mac_min) {
        Ok(())
    } else {
        Err(InputError::new(
            "mac_min",
            format!("{mac_min} is not a MAC: it lies in 0..1"),
        )
        .hint(
            "pairs below it are reported unpaired; 0.6 is a common choice, 0.9 a good correlation",
        ))
    }
}

/// Assembles the model, solves for its lowest modes (`count`, default
/// [`model_mode_count`]) and correlates them with the test at the test's points.
pub fn correlate_model(
    model: &Model,
    test: &TestModes,
    mac_min: f64,
    count: Option<usize>,
) -> Result<(Correlation, Modes), Error> {
    check_mac_min(mac_min)?;
    let s = crate::assembly::assemble(model);
    let t = observation(model, &s.dofs, &test.points)?;
    let n =
        count.unwrap_or_else(|| model_mode_count(test.modes.len(), crate::modal::available(&s)));
    if n == 0 {
        return Err(InputError::new("count", "0 model modes: nothing to compare").into());
    }
    let modes = crate::modal::solve(&s, Some(n))?;
    let mut c = correlate(test, &modes, &t, mac_min);
    c.warnings.extend(modes.warnings.iter().cloned());
    Ok((c, modes))
}
