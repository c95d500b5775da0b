//! Universal File Format (UFF/UNV, ASCII), the exchange format of experimental modal analysis:
//! the datasets a ground-vibration test needs, read and written as pyuff (PyPI `pyuff`, the
//! reference implementation the tests compare with) does.
//!
//! - 164 units: the factors that convert the file's units to SI (SI = value / factor, so a file
//!   in millimetres has length factor 1000); without it the file is taken as SI.
//! - 2411 nodes (double precision: `4I10` then `3E25.16`) and 15 nodes (the older single-line
//!   form, label, 3 coordinate systems and x y z); labels need not be contiguous.
//! - 55 data at nodes: analysis type 2 (real normal modes; record 8 holds the frequency in Hz),
//!   3 or 7 (complex modes; record 8 holds the eigenvalue s in rad/s), 3 or 6 values a node
//!   (`6E13.5` per line, complex values as re, im pairs).
//!
//! Every dataset is framed by lines holding `-1` in columns 1–6; a dataset this module does not
//! read (58 functions, 151 header, …) is listed in [`UffFile::skipped`] so a caller can say it.

use std::path::Path;

use crate::error::{Error, InputError};

/// A node of dataset 2411 or 15: its label and coordinates (in the file's units; see
/// [`UffFile::length_to_si`]).
#[derive(Debug, Clone, PartialEq)]
pub struct UffNode {
    pub label: i64,
    pub xyz: [f64; 3],
}

/// One dataset 55 (data at nodes) of a modal analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct UffMode {
    /// 1-based line of the dataset's first `-1` in the file.
    pub line: usize,
    /// The five 80-character ID lines.
    pub ids: Vec<String>,
    /// 2 normal modes, 3 complex eigenvalue (first order), 7 complex eigenvalue (second order).
    pub analysis_type: i64,
    /// 2 = 3 DoF translation, 3 = 3 translations + 3 rotations (UFF data characteristic).
    pub data_ch: i64,
    pub load_case: i64,
    pub mode_n: i64,
    /// Natural frequency (Hz): record 8 of a normal mode, |s|/(2π) of a complex one.
    pub f_hz: f64,
    /// Complex eigenvalue s = re + i·im (rad/s), complex modes only.
    pub eigenvalue: Option<(f64, f64)>,
    /// Node labels in file order.
    pub nodes: Vec<i64>,
    /// Per node, `values_per_node` (re, im) pairs (im = 0 for real data), in DoF order x, y, z
    /// (then rx, ry, rz).
    pub values: Vec<Vec<(f64, f64)>>,
    pub complex: bool,
}

/// The datasets of a UFF file that flexwing reads.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UffFile {
    /// Dataset 164's length factor (file unit per metre), `None` without a 164.
    pub length_factor: Option<f64>,
    pub nodes: Vec<UffNode>,
    pub modes: Vec<UffMode>,
    /// Datasets left out: (dataset number, 1-based line).
    pub skipped: Vec<(i64, usize)>,
}

impl UffFile {
    /// The factor from the file's length unit to metres: 1 / (164's length factor).
    pub fn length_to_si(&self) -> f64 {
        self.length_factor.map_or(1.0, |f| 1.0 / f)
    }
}

/// A problem in a UFF file, at a line.
fn bad(path: &Path, line: usize, field: &str, msg: impl Into<String>) -> Error {
    let mut e = InputError::new(field, msg)
        .in_file(path)
        .hint("an ASCII UFF file: datasets framed by lines of -1, as pyuff writes them");
    e.location = Some((line, 1));
    e.into()
}

/// Parses one number of a UFF field: Fortran `D` exponents allowed.
fn number(s: &str) -> Option<f64> {
    let t = s.trim();
    if t.is_empty() {
        return None;
    }
    t.replace(['D', 'd'], "E").parse::<f64>().ok()
}

fn integer(s: &str) -> Option<i64> {
    let t = s.trim();
    t.parse::<i64>()
        .ok()
        .or_else(|| number(t).filter(|x| x.fract() == 0.0).map(|x| x as i64))
}

/// Fixed-width fields of `width` characters (the last one may be short); a line of
/// whitespace-separated numbers that does not fit the columns is split at the blanks.
fn fields(line: &str, width: usize) -> Vec<f64> {
    let chars: Vec<char> = line.trim_end().chars().collect();
    let fixed: Option<Vec<f64>> = chars
        .chunks(width)
        .map(|c| number(&c.iter().collect::<String>()))
        .collect();
    fixed.unwrap_or_else(|| line.split_whitespace().filter_map(number).collect())
}

/// Reads a UFF file.
pub fn read(path: &Path) -> Result<UffFile, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    parse(&text, path)
}

/// Whether a text looks like UFF: its first non-blank line is the `-1` delimiter.
pub fn looks_like_uff(text: &str) -> bool {
    text.lines().find(|l| !l.trim().is_empty()).map(str::trim) == Some("-1")
}

/// Parses the text of a UFF file (`path` names it in errors).
pub fn parse(text: &str, path: &Path) -> Result<UffFile, Error> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = UffFile::default();
    let mut i = 0;
    while i < lines.len() {
        if lines[i].trim().is_empty() {
            i += 1;
            continue;
        }
        if lines[i].trim() != "-1" {
            return Err(bad(
                path,
                i + 1,
                "dataset",
                format!("expected the delimiter -1, found '{}'", lines[i].trim()),
            ));
        }
        let start = i;
        let Some(kind_line) = lines.get(i + 1) else {
            break; // a trailing delimiter
        };
        let kind = kind_line
            .get(..6.min(kind_line.len()))
            .and_then(integer)
            .or_else(|| kind_line.split_whitespace().next().and_then(integer))
            .ok_or_else(|| {
                bad(
                    path,
                    i + 2,
                    "dataset",
                    format!("'{}' is not a dataset number", kind_line.trim()),
                )
            })?;
        let mut end = i + 2;
        while end < lines.len() && lines[end].trim() != "-1" {
            end += 1;
        }
        if end == lines.len() {
            return Err(bad(
                path,
                start + 1,
                &format!("dataset {kind}"),
                "the file ends before the closing -1",
            ));
        }
        let body = &lines[i + 2..end];
        let first = i + 3; // 1-based line of body[0]
        match kind {
            164 => out.length_factor = Some(units(body, first, path)?),
            2411 => out.nodes.extend(nodes_2411(body, first, path)?),
            15 => out.nodes.extend(nodes_15(body, first, path)?),
            55 => out.modes.push(mode_55(body, first, start + 1, path)?),
            k => out.skipped.push((k, start + 1)),
        }
        i = end + 1;
    }
    Ok(out)
}

fn units(body: &[&str], first: usize, path: &Path) -> Result<f64, Error> {
    let rest: Vec<&str> = body
        .iter()
        .skip(1)
        .flat_map(|l| l.split_whitespace())
        .collect();
    let length = rest.first().and_then(|s| number(s));
    match length {
        Some(f) if f.is_finite() && f > 0.0 => Ok(f),
        _ => Err(bad(
            path,
            first + 1,
            "dataset 164 length",
            format!(
                "length factor '{}' is not a positive number",
                rest.first().unwrap_or(&"")
            ),
        )),
    }
}

fn nodes_2411(body: &[&str], first: usize, path: &Path) -> Result<Vec<UffNode>, Error> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < body.len() {
        if body[k].trim().is_empty() {
            k += 1;
            continue;
        }
        let head: Vec<i64> = body[k].split_whitespace().filter_map(integer).collect();
        let coords: Vec<f64> = body
            .get(k + 1)
            .map(|l| l.split_whitespace().filter_map(number).collect())
            .unwrap_or_default();
        if head.len() != 4 || coords.len() != 3 || coords.iter().any(|c| !c.is_finite()) {
            return Err(bad(
                path,
                first + k,
                "dataset 2411",
                "a node is two records: label, 3 coordinate systems / colour (4I10), then x y z (3E25.16)",
            ));
        }
        out.push(UffNode {
            label: head[0],
            xyz: [coords[0], coords[1], coords[2]],
        });
        k += 2;
    }
    Ok(out)
}

fn nodes_15(body: &[&str], first: usize, path: &Path) -> Result<Vec<UffNode>, Error> {
    let mut out = Vec::new();
    for (k, l) in body
        .iter()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let v: Vec<f64> = l.split_whitespace().filter_map(number).collect();
        if v.len() != 7 || v[0].fract() != 0.0 || v.iter().any(|c| !c.is_finite()) {
            return Err(bad(
                path,
                first + k,
                "dataset 15",
                "a node is one record: label, 3 coordinate systems / colour, x y z",
            ));
        }
        out.push(UffNode {
            label: v[0] as i64,
            xyz: [v[4], v[5], v[6]],
        });
    }
    Ok(out)
}

fn mode_55(body: &[&str], first: usize, line: usize, path: &Path) -> Result<UffMode, Error> {
    let err = |k: usize, msg: String| bad(path, first + k, "dataset 55", msg);
    if body.len() < 8 {
        return Err(err(0, "a header of 8 records is missing".into()));
    }
    let ids: Vec<String> = body[..5].iter().map(|s| s.trim_end().to_string()).collect();
    let r6: Vec<i64> = body[5].split_whitespace().filter_map(integer).collect();
    if r6.len() < 6 {
        return Err(err(
            5,
            format!("record 6 '{}' needs 6 integers", body[5].trim()),
        ));
    }
    let (analysis_type, data_ch, data_type, per_node) = (r6[1], r6[2], r6[4], r6[5]);
    let complex = match data_type {
        2 => false,
        5 => true,
        t => {
            return Err(err(
                5,
                format!("data type {t}: only real (2) and complex (5) single precision data"),
            ));
        }
    };
    if !matches!(analysis_type, 2 | 3 | 7) {
        return Err(err(
            5,
            format!(
                "analysis type {analysis_type} is not a modal analysis (2 normal modes, 3 or 7 complex modes)"
            ),
        ));
    }
    if per_node != 3 && per_node != 6 {
        return Err(err(5, format!("{per_node} values a node: 3 or 6")));
    }
    let r7: Vec<i64> = body[6].split_whitespace().filter_map(integer).collect();
    if r7.len() < 4 {
        return Err(err(
            6,
            format!("record 7 '{}' needs 4 integers", body[6].trim()),
        ));
    }
    let r8 = fields(body[7], 13);
    let (f_hz, eigenvalue) = if analysis_type == 2 {
        (r8.first().copied().unwrap_or(f64::NAN), None)
    } else {
        let (re, im) = (
            r8.first().copied().unwrap_or(f64::NAN),
            r8.get(1).copied().unwrap_or(f64::NAN),
        );
        (re.hypot(im) / (2.0 * std::f64::consts::PI), Some((re, im)))
    };
    if !(f_hz.is_finite() && f_hz > 0.0) {
        return Err(err(
            7,
            format!(
                "record 8 '{}': the frequency must be a positive number",
                body[7].trim()
            ),
        ));
    }
    let per_node = per_node as usize;
    let numbers_per_node = if complex { 2 * per_node } else { per_node };
    let mut nodes = Vec::new();
    let mut values = Vec::new();
    let mut k = 8;
    while k < body.len() {
        if body[k].trim().is_empty() {
            k += 1;
            continue;
        }
        let label = integer(body[k])
            .ok_or_else(|| err(k, format!("'{}' is not a node label", body[k].trim())))?;
        let mut v = Vec::new();
        k += 1;
        while v.len() < numbers_per_node && k < body.len() {
            v.extend(fields(body[k], 13));
            k += 1;
        }
        if v.len() != numbers_per_node || v.iter().any(|x| !x.is_finite()) {
            return Err(err(
                k.saturating_sub(1),
                format!("node {label}: {numbers_per_node} finite values expected"),
            ));
        }
        let pairs = if complex {
            v.chunks(2).map(|c| (c[0], c[1])).collect()
        } else {
            v.iter().map(|&x| (x, 0.0)).collect()
        };
        nodes.push(label);
        values.push(pairs);
    }
    Ok(UffMode {
        line,
        ids,
        analysis_type,
        data_ch,
        load_case: r7[2],
        mode_n: r7[3],
        f_hz,
        eigenvalue,
        nodes,
        values,
        complex,
    })
}

/// C's `%W.Pe`: a mantissa with P decimals, `e`, a sign and at least two exponent digits,
/// right-aligned in W columns (Rust's `{:e}` writes `1.5e0`, which pyuff reads but does not write).
pub fn c_exp(x: f64, width: usize, precision: usize) -> String {
    let s = format!("{x:.precision$e}");
    let s = match s.split_once('e') {
        Some((m, e)) => {
            let (sign, digits) = match e.strip_prefix('-') {
                Some(d) => ('-', d),
                None => ('+', e),
            };
            format!("{m}e{sign}{digits:0>2}")
        }
        None => s, // inf, NaN
    };
    format!("{s:>width$}")
}

/// The `-1` / dataset-number header as pyuff writes it (`%6i\n%6i%74s\n`).
fn header(out: &mut String, kind: i64) {
    out.push_str(&format!("{:>6}\n{:>6}{:74}\n", -1, kind, " "));
}

/// Dataset 2411 for `nodes` (coordinate systems 1, colour 11: pyuff's defaults for a test
/// geometry), in metres.
pub fn write_2411(out: &mut String, nodes: &[UffNode]) {
    header(out, 2411);
    for n in nodes {
        out.push_str(&format!("{:>10}{:>10}{:>10}{:>10}\n", n.label, 1, 1, 11));
        for c in n.xyz {
            out.push_str(&c_exp(c, 25, 16));
        }
        out.push('\n');
    }
    out.push_str(&format!("{:>6}\n", -1));
}

/// Dataset 164 declaring SI (units code 1, all factors 1), as pyuff writes it.
pub fn write_164_si(out: &mut String) {
    header(out, 164);
    out.push_str(&format!("{:>10}{:>20}{:>10}\n", 1, "SI", 1));
    let line = format!(
        "{}{}{}\n{}\n",
        c_exp(1.0, 25, 16),
        c_exp(1.0, 25, 16),
        c_exp(1.0, 25, 16),
        c_exp(273.15, 25, 16)
    );
    out.push_str(&line.replace("e+", "D+").replace("e-", "D-"));
    out.push_str(&format!("{:>6}\n", -1));
}

/// One dataset 55 of a real normal mode: 3 translations a node (x, y, z), the given `z` values
/// and x = y = 0, frequency in Hz, unit modal mass, no damping.
pub fn write_55_real(out: &mut String, ids: [&str; 5], mode_n: i64, f_hz: f64, z: &[(i64, f64)]) {
    header(out, 55);
    for id in ids {
        let id: String = id.chars().take(80).collect();
        out.push_str(&format!("{id:<80}\n"));
    }
    // Record 6: model type 1 (structural), analysis 2 (normal modes), data characteristic 2
    // (3 DoF translation), specific data type 8 (displacement), data type 2 (real), 3 values.
    out.push_str(&format!(
        "{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}\n",
        1, 2, 2, 8, 2, 3
    ));
    out.push_str(&format!("{:>10}{:>10}{:>10}{:>10}\n", 2, 4, 1, mode_n));
    out.push_str(&format!(
        "{}{}{}{}\n",
        c_exp(f_hz, 13, 5),
        c_exp(1.0, 13, 5),
        c_exp(0.0, 13, 5),
        c_exp(0.0, 13, 5)
    ));
    for &(label, v) in z {
        out.push_str(&format!("{label:>10}\n"));
        out.push_str(&format!(
            "{}{}{}\n",
            c_exp(0.0, 13, 5),
            c_exp(0.0, 13, 5),
            c_exp(v, 13, 5)
        ));
    }
    out.push_str(&format!("{:>6}\n", -1));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c_format_matches_printf() {
        assert_eq!(c_exp(1.5, 13, 5), "  1.50000e+00");
        assert_eq!(c_exp(-2.5e-12, 13, 5), " -2.50000e-12");
        assert_eq!(c_exp(0.0, 13, 5), "  0.00000e+00");
        assert_eq!(c_exp(1e100, 13, 5), " 1.00000e+100");
        assert_eq!(c_exp(0.1, 25, 16), "   1.0000000000000001e-01");
    }

    #[test]
    fn fixed_columns_without_blanks() {
        assert_eq!(
            fields("-1.00000e-100-2.00000e-100  3.00000e+00", 13),
            vec![-1e-100, -2e-100, 3.0]
        );
        assert_eq!(fields("  1.0D+00  2", 13), vec![1.0, 2.0]);
    }
}
