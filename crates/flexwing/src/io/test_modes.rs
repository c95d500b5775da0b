//! Measured modes and test points from files, and the model's modes at test points as UFF.
//!
//! Two forms of a test ([`read_test_modes`], chosen by content: a UFF file starts with `-1`):
//! - UFF ([`super::uff`]): nodes from 2411 (or 15), modes from 55, coordinates converted to
//!   metres by dataset 164 when there is one. A node's (x, y) are the wing frame's: x aft of the
//!   elastic axis, y spanwise; its z coordinate is not used. Only the +z translation is a
//!   measurement flexwing can compare: a mode with x or y translations or rotations above the
//!   printed precision is refused, not cut down.
//! - CSV: a header row `y_m,x_m,F1,F2,…` whose mode columns are the frequencies in Hz, then one
//!   row a point, y and x (m) and the mode's z at the point; an empty cell (or `nan`) is a point
//!   not measured in that mode; lines from `#` are comments.
//!
//! A complex mode is made real by dividing it by its largest component and keeping the real
//! part (for a lightly, proportionally damped structure the imaginary part is round-off); when
//! ‖Im‖/‖Re‖ of the normalised vector exceeds [`COMPLEXITY_WARNING`] that is a warning.

use std::path::Path;

use super::uff::{self, UffFile, UffNode};
use crate::correlation::{TestMode, TestModes, TestPoint};
use crate::error::{Error, InputError};

/// ‖Im‖/‖Re‖ of a normalised complex mode above which it is "far from real": a phase scatter of
/// about 6° between the points.
pub const COMPLEXITY_WARNING: f64 = 0.1;

/// In-plane translations or rotations of a UFF mode above this fraction of its largest z value
/// are a measurement of a direction flexwing does not model: refused. 1e-5 is the relative
/// resolution of the `E13.5` fields (six significant digits), so a written zero passes.
pub const OTHER_DIRECTION_TOLERANCE: f64 = 1e-5;

fn read_text(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })
}

fn input(path: &Path, line: Option<usize>, field: &str, msg: String, hint: &str) -> Error {
    let mut e = InputError::new(field, msg).in_file(path).hint(hint);
    e.location = line.map(|l| (l, 1));
    e.into()
}

/// Reads measured modes from a UFF or CSV file.
pub fn read_test_modes(path: &Path) -> Result<TestModes, Error> {
    let text = read_text(path)?;
    let t = if uff::looks_like_uff(&text) {
        from_uff(&uff::parse(&text, path)?, path)?
    } else {
        from_csv(&text, path)?
    };
    if t.modes.is_empty() {
        return Err(input(
            path,
            None,
            "modes",
            "the file holds no modes".into(),
            "UFF dataset 55 (normal or complex modes) or CSV columns after y_m,x_m",
        ));
    }
    Ok(t)
}

/// Reads test points: a UFF file's nodes (2411 or 15) or a CSV of `y_m,x_m` rows (a header row
/// first).
pub fn read_points(path: &Path) -> Result<Vec<TestPoint>, Error> {
    let text = read_text(path)?;
    let points = if uff::looks_like_uff(&text) {
        let f = uff::parse(&text, path)?;
        check_labels(&f.nodes, path)?;
        let s = f.length_to_si();
        f.nodes
            .iter()
            .map(|n| TestPoint {
                label: n.label,
                y_m: n.xyz[1] * s,
                x_m: n.xyz[0] * s,
            })
            .collect()
    } else {
        let rows = csv_rows(&text, path)?;
        let mut out = Vec::new();
        for (line, cells) in rows.iter().skip(1) {
            let v = numbers(cells, *line, path)?;
            if v.len() != 2 || v.iter().any(|x| !x.is_finite()) {
                return Err(input(
                    path,
                    Some(*line),
                    "points",
                    format!("'{}': a point is y_m,x_m", cells.join(",")),
                    "one row a point: y (m, spanwise from the root), x (m, aft of the elastic axis)",
                ));
            }
            out.push(TestPoint {
                label: out.len() as i64 + 1,
                y_m: v[0],
                x_m: v[1],
            });
        }
        out
    };
    if points.is_empty() {
        return Err(input(
            path,
            None,
            "points",
            "the file holds no points".into(),
            "UFF nodes (2411) or CSV rows y_m,x_m",
        ));
    }
    Ok(points)
}

fn check_labels(nodes: &[UffNode], path: &Path) -> Result<(), Error> {
    let mut seen = std::collections::BTreeSet::new();
    for n in nodes {
        if !seen.insert(n.label) {
            return Err(input(
                path,
                None,
                "dataset 2411",
                format!("node {} is defined twice", n.label),
                "node labels must be unique",
            ));
        }
    }
    Ok(())
}

/// Measured modes from a parsed UFF file.
pub fn from_uff(f: &UffFile, path: &Path) -> Result<TestModes, Error> {
    check_labels(&f.nodes, path)?;
    let s = f.length_to_si();
    let mut warnings = Vec::new();
    for (k, line) in &f.skipped {
        warnings.push(format!(
            "{}: dataset {k} at line {line} is not read (flexwing reads 15, 164, 2411 and 55)",
            path.display()
        ));
    }
    // The points: the nodes some mode measures, in node order of the file.
    let measured: std::collections::BTreeSet<i64> = f
        .modes
        .iter()
        .flat_map(|m| m.nodes.iter().copied())
        .collect();
    for m in &f.modes {
        if let Some(l) = m
            .nodes
            .iter()
            .find(|l| !f.nodes.iter().any(|n| n.label == **l))
        {
            return Err(input(
                path,
                Some(m.line),
                "dataset 55",
                format!(
                    "mode {} has data at node {l}, which no dataset 2411 or 15 defines",
                    m.mode_n
                ),
                "every measured node needs its coordinates",
            ));
        }
    }
    let nodes: Vec<&UffNode> = f
        .nodes
        .iter()
        .filter(|n| measured.contains(&n.label))
        .collect();
    let unused = f.nodes.len() - nodes.len();
    if unused > 0 {
        warnings.push(format!(
            "{}: {unused} node(s) without data in any mode are left out",
            path.display()
        ));
    }
    let points: Vec<TestPoint> = nodes
        .iter()
        .map(|n| TestPoint {
            label: n.label,
            y_m: n.xyz[1] * s,
            x_m: n.xyz[0] * s,
        })
        .collect();
    let mut modes = Vec::new();
    for m in &f.modes {
        let err = |msg: String, hint: &str| input(path, Some(m.line), "dataset 55", msg, hint);
        // z is the third value of a node (x, y, z[, rx, ry, rz]).
        let mut z: Vec<(f64, f64)> = Vec::with_capacity(m.nodes.len());
        let mut other = 0.0_f64;
        for v in &m.values {
            z.push(v[2]);
            for (d, c) in v.iter().enumerate() {
                if d != 2 {
                    other = other.max(c.0.hypot(c.1));
                }
            }
        }
        let zmax = z.iter().map(|c| c.0.hypot(c.1)).fold(0.0, f64::max);
        if zmax == 0.0 {
            return Err(err(
                format!("mode {}: every z translation is zero", m.mode_n),
                "a test point measures the +z translation",
            ));
        }
        if other > OTHER_DIRECTION_TOLERANCE * zmax {
            return Err(err(
                format!(
                    "mode {} has x/y translations or rotations up to {other:e} (largest z {zmax:e}): flexwing's test points measure the +z translation only",
                    m.mode_n
                ),
                "give the z translations (the other values 0) or leave those directions out of the test",
            ));
        }
        let real: Vec<f64> = if m.complex {
            // Divide by the largest component c_k: (a + ib)/(c + id) = (a + ib)(c − id)/|c_k|².
            let (kc, kd) = z
                .iter()
                .copied()
                .max_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)))
                .unwrap_or((1.0, 0.0));
            let d2 = kc * kc + kd * kd;
            let n: Vec<(f64, f64)> = z
                .iter()
                .map(|&(a, b)| ((a * kc + b * kd) / d2, (b * kc - a * kd) / d2))
                .collect();
            let re: f64 = n.iter().map(|c| c.0 * c.0).sum::<f64>().sqrt();
            let im: f64 = n.iter().map(|c| c.1 * c.1).sum::<f64>().sqrt();
            if im > COMPLEXITY_WARNING * re {
                warnings.push(format!(
                    "{}: complex mode {} ({:.4} Hz) is far from real: ‖Im‖/‖Re‖ = {:.3} after normalising by its largest component (> {COMPLEXITY_WARNING}); its real part is compared",
                    path.display(),
                    m.mode_n,
                    m.f_hz,
                    im / re
                ));
            }
            n.iter().map(|c| c.0).collect()
        } else {
            z.iter().map(|c| c.0).collect()
        };
        let mut shape = vec![f64::NAN; points.len()];
        for (l, v) in m.nodes.iter().zip(real) {
            let k = points.iter().position(|p| p.label == *l).unwrap_or(0);
            if shape[k].is_finite() {
                return Err(err(
                    format!("mode {} has node {l} twice", m.mode_n),
                    "one record a node",
                ));
            }
            shape[k] = v;
        }
        let missing = shape.iter().filter(|v| v.is_nan()).count();
        if missing > 0 {
            warnings.push(format!(
                "{}: mode {} ({:.4} Hz) was not measured at {missing} of the {} points; its MAC uses the others",
                path.display(),
                m.mode_n,
                m.f_hz,
                points.len()
            ));
        }
        modes.push(TestMode {
            f_hz: m.f_hz,
            shape,
        });
    }
    Ok(TestModes {
        points,
        modes,
        warnings,
    })
}

/// Non-comment CSV rows with their 1-based line numbers.
fn csv_rows(text: &str, path: &Path) -> Result<Vec<(usize, Vec<String>)>, Error> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| {
            input(
                path,
                e.position().map(|p| p.line() as usize),
                "csv",
                e.to_string(),
                "comma-separated values",
            )
        })?;
        let line = rec.position().map_or(0, |p| p.line() as usize);
        if rec.iter().all(|c| c.is_empty()) {
            continue;
        }
        out.push((line, rec.iter().map(str::to_string).collect()));
    }
    Ok(out)
}

/// The numbers of a row; an empty cell or `nan` is NaN.
fn numbers(cells: &[String], line: usize, path: &Path) -> Result<Vec<f64>, Error> {
    cells
        .iter()
        .map(|c| {
            if c.is_empty() || c.eq_ignore_ascii_case("nan") {
                Ok(f64::NAN)
            } else {
                c.parse::<f64>().map_err(|_| {
                    input(
                        path,
                        Some(line),
                        "csv",
                        format!("'{c}' is not a number"),
                        "numbers in SI units; an empty cell is a point not measured",
                    )
                })
            }
        })
        .collect()
}

/// Measured modes from the CSV form (module doc).
pub fn from_csv(text: &str, path: &Path) -> Result<TestModes, Error> {
    const HINT: &str = "a header row y_m,x_m,F1_hz,F2_hz,… (the mode columns' frequencies in Hz), then one row a point: y_m,x_m,z1,z2,…";
    let rows = csv_rows(text, path)?;
    let Some((hline, header)) = rows.first() else {
        return Err(input(path, None, "csv", "the file is empty".into(), HINT));
    };
    if header.len() < 3 {
        return Err(input(
            path,
            Some(*hline),
            "csv",
            format!("header '{}' has no mode column", header.join(",")),
            HINT,
        ));
    }
    let f: Vec<f64> = numbers(&header[2..], *hline, path)?;
    if let Some(bad) = f.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
        return Err(input(
            path,
            Some(*hline),
            "csv",
            format!(
                "header cell '{}' is not a frequency in Hz > 0",
                header[bad + 2]
            ),
            HINT,
        ));
    }
    let mut points = Vec::new();
    let mut shapes: Vec<Vec<f64>> = vec![Vec::new(); f.len()];
    for (line, cells) in rows.iter().skip(1) {
        let v = numbers(cells, *line, path)?;
        if v.len() != f.len() + 2 || !v[0].is_finite() || !v[1].is_finite() {
            return Err(input(
                path,
                Some(*line),
                "csv",
                format!(
                    "a point row needs y_m, x_m and {} mode value(s); got '{}'",
                    f.len(),
                    cells.join(",")
                ),
                HINT,
            ));
        }
        points.push(TestPoint {
            label: points.len() as i64 + 1,
            y_m: v[0],
            x_m: v[1],
        });
        for (j, s) in shapes.iter_mut().enumerate() {
            s.push(v[j + 2]);
        }
    }
    let mut warnings = Vec::new();
    for (j, s) in shapes.iter().enumerate() {
        if s.iter().all(|x| x.is_nan() || *x == 0.0) {
            return Err(input(
                path,
                None,
                "csv",
                format!("mode column {} ({} Hz) has no non-zero value", j + 1, f[j]),
                HINT,
            ));
        }
        let missing = s.iter().filter(|x| x.is_nan()).count();
        if missing > 0 {
            warnings.push(format!(
                "{}: mode {} ({} Hz) was not measured at {missing} of the {} points; its MAC uses the others",
                path.display(),
                j + 1,
                f[j],
                points.len()
            ));
        }
    }
    Ok(TestModes {
        points,
        modes: f
            .iter()
            .zip(shapes)
            .map(|(&f_hz, shape)| TestMode { f_hz, shape })
            .collect(),
        warnings,
    })
}

/// A model's modes at test points as UFF: 164 (SI), 2411 (the points at (x, y, 0) m), then one
/// 55 a mode (real normal mode, frequency in Hz, the z translations `psi[(point, mode)]`).
pub fn model_modes_uff(
    title: &str,
    points: &[TestPoint],
    f_hz: &[f64],
    names: &[String],
    psi: &faer::Mat<f64>,
) -> String {
    let mut out = String::new();
    uff::write_164_si(&mut out);
    let nodes: Vec<UffNode> = points
        .iter()
        .map(|p| UffNode {
            label: p.label,
            xyz: [p.x_m, p.y_m, 0.0],
        })
        .collect();
    uff::write_2411(&mut out, &nodes);
    for (j, f) in f_hz.iter().enumerate() {
        let z: Vec<(i64, f64)> = points
            .iter()
            .enumerate()
            .map(|(k, p)| (p.label, psi[(k, j)]))
            .collect();
        let id2 = format!("flexwing model mode {} ({})", j + 1, names[j]);
        let id3 = format!("f = {f} Hz");
        uff::write_55_real(
            &mut out,
            [
                title,
                &id2,
                &id3,
                "z = v - x*phi at the test points, mass-normalised shape",
                "NONE",
            ],
            j as i64 + 1,
            *f,
            &z,
        );
    }
    out
}
