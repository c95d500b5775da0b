//! Reading a labelled state space back: the `.json`, `.npz` and `.mat` files flexwing writes
//! ([`super::export`]), the same files written by NumPy (`numpy.savez`) or SciPy
//! (`scipy.io.savemat`), and a MATLAB `ss` saved as its matrices and names
//! (`A = K.A; …; InputName = K.InputName; OutputName = K.OutputName; Ts = K.Ts;
//! save K.mat A B C D InputName OutputName Ts`). A MATLAB `ss` object saved as itself is an
//! opaque class no reader outside MATLAB can decode; it is refused with that hint.
//!
//! Variables (any one spelling of each): `a`/`A`, `b`/`B`, `c`/`C`, `d`/`D`; the sample time
//! `dt`/`Ts` (s; 0 or absent: continuous; MATLAB's −1, "unspecified", is refused: the loop
//! needs the rate); the channel labels `inputs`/`InputName` and `outputs`/`OutputName` (cell
//! arrays of char rows, a char matrix, or string arrays), `states`/`StateName` optional.
//! Labels are kept as written; the closed loop matches them by
//! [`crate::assembly::channels::canonical_label`], so `flap1_command` and `flap1.command` are one
//! channel. Every problem is an [`Error::Input`] naming the file and the variable.
//!
//! The MAT-file reader covers level 5 (MATLAB v5/v6/v7, little-endian, compressed or not):
//! numeric classes stored in any numeric data type (MATLAB stores integral doubles as small
//! integers), char (UTF-8, UTF-16, Latin-1 storage), cell arrays; complex, sparse, struct and
//! object arrays are refused by name. Format: MathWorks, "MAT-File Format", R2018a, ch. 1.

use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

use faer::Mat;

use super::export::ExportFormat;
use crate::error::{Error, InputError};
use crate::statespace::StateSpace;

/// A variable of a file: a real matrix (column-major data) or a list of strings.
#[derive(Debug, Clone)]
enum Value {
    Matrix {
        rows: usize,
        cols: usize,
        data: Vec<f64>,
    },
    Strings(Vec<String>),
    /// What the reader does not take, with its description (`a complex matrix`).
    Unsupported(String),
}

fn bad(path: &Path, field: &str, message: impl Into<String>) -> Error {
    InputError::new(field, message).in_file(path).into()
}

/// Reads the state space in `path` (format by extension, as [`ExportFormat::from_path`]).
pub fn read_state_space(path: &Path) -> Result<StateSpace, Error> {
    let format = ExportFormat::from_path(path)?;
    let bytes = std::fs::read(path).map_err(|e| {
        Error::from(
            InputError::new("", format!("cannot read the file: {e}"))
                .in_file(path)
                .hint("a .json, .npz or .mat state space (flexwing's export, or A, B, C, D with InputName/OutputName)"),
        )
    })?;
    let vars = match format {
        ExportFormat::Json => json_vars(path, &bytes)?,
        ExportFormat::Npz => npz_vars(path, &bytes)?,
        ExportFormat::Mat => mat_vars(path, &bytes)?,
    };
    assemble(path, vars)
}

/// The state space from the variables: names resolved, shapes and values checked.
fn assemble(path: &Path, vars: HashMap<String, Value>) -> Result<StateSpace, Error> {
    let get = |names: &[&str]| -> Option<(String, Value)> {
        names
            .iter()
            .find_map(|n| vars.get(*n).map(|v| (n.to_string(), v.clone())))
    };
    let labels = |names: &[&str], required: bool| -> Result<Option<Vec<String>>, Error> {
        let Some((var, v)) = get(names) else {
            if required {
                return Err(bad(
                    path,
                    &format!("controller.{}", names[0]),
                    format!(
                        "missing: the controller's channels are connected by label ({} or {})",
                        names[0], names[1]
                    ),
                ));
            }
            return Ok(None);
        };
        // The controller's channel lists, as the docs and the closed loop name them.
        let name = format!("controller.{}", names[0]);
        let label_hint = "save labels as numpy.array(list_of_str) (a '<U' string array, not dtype=object), or as a MATLAB cell array of char";
        match v {
            Value::Strings(s) => {
                if let Some(i) = s.iter().position(|l| l.trim().is_empty()) {
                    return Err(InputError::new(
                        name,
                        format!("channel {} has an empty name", i + 1),
                    )
                    .in_file(path)
                    .hint("name every channel as the plant does, e.g. flap1_command, root_bending_moment")
                    .into());
                }
                Ok(Some(s.iter().map(|l| l.trim().to_string()).collect()))
            }
            Value::Matrix { rows, cols, .. } if rows * cols == 0 => Ok(Some(Vec::new())),
            Value::Matrix { .. } => Err(InputError::new(
                name,
                format!("({var}) must be a list of strings, got numbers"),
            )
            .in_file(path)
            .hint(label_hint)
            .into()),
            Value::Unsupported(what) => Err(InputError::new(
                name,
                format!("({var}) must be a list of strings, got {what}"),
            )
            .in_file(path)
            .hint(label_hint)
            .into()),
        }
    };
    let inputs = labels(&["inputs", "InputName"], true)?.unwrap_or_default();
    let outputs = labels(&["outputs", "OutputName"], true)?.unwrap_or_default();
    let states = labels(&["states", "StateName"], false)?;
    let (m, p) = (inputs.len(), outputs.len());
    let matrix = |names: &[&str]| -> Result<Option<(String, Mat<f64>)>, Error> {
        let Some((name, v)) = get(names) else {
            return Ok(None);
        };
        match v {
            Value::Matrix { rows, cols, data } => {
                if let Some(k) = data.iter().position(|x| !x.is_finite()) {
                    return Err(bad(
                        path,
                        &name,
                        format!(
                            "entry ({}, {}) is {}",
                            k % rows.max(1) + 1,
                            k / rows.max(1) + 1,
                            data[k]
                        ),
                    ));
                }
                Ok(Some((
                    name,
                    Mat::from_fn(rows, cols, |i, j| data[i + rows * j]),
                )))
            }
            Value::Strings(_) => Err(bad(path, &name, "must be a real matrix, got strings")),
            Value::Unsupported(what) => Err(bad(
                path,
                &name,
                format!("must be a real matrix, got {what}"),
            )),
        }
    };
    let d = matrix(&["d", "D"])?;
    let (Some(a), Some(b), Some(c)) = (
        matrix(&["a", "A"])?,
        matrix(&["b", "B"])?,
        matrix(&["c", "C"])?,
    ) else {
        let missing: Vec<&str> = [("A", ["a", "A"]), ("B", ["b", "B"]), ("C", ["c", "C"])]
            .iter()
            .filter(|(_, n)| get(n).is_none())
            .map(|(k, _)| *k)
            .collect();
        return Err(bad(
            path,
            missing[0],
            format!("missing (the file has {})", {
                let mut k: Vec<&String> = vars.keys().collect();
                k.sort();
                k.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
            }),
        ));
    };
    // n from A; a MATLAB static gain saves A as [] (0×0) with B 0×m, C p×0.
    let n = a.1.nrows();
    let d = d.unwrap_or_else(|| ("D".to_string(), Mat::zeros(p, m)));
    for (name, mat, rows, cols) in [
        (&a.0, &a.1, n, n),
        (&b.0, &b.1, n, m),
        (&c.0, &c.1, p, n),
        (&d.0, &d.1, p, m),
    ] {
        // An empty matrix saved without its shape (0×0, a JSON `[]`) stands for any empty one.
        let empty_ok = mat.nrows() * mat.ncols() == 0 && rows * cols == 0;
        if (mat.nrows() != rows || mat.ncols() != cols) && !empty_ok {
            return Err(InputError::new(
                name.clone(),
                format!(
                    "is {}×{}, expected {rows}×{cols} ({n} states, {m} inputs, {p} outputs from A and the labels)",
                    mat.nrows(),
                    mat.ncols()
                ),
            )
            .in_file(path)
            .into());
        }
    }
    let dt = match get(&["dt", "Ts"]) {
        None => 0.0,
        Some((name, Value::Matrix { data, .. })) if data.len() == 1 => {
            let dt = data[0];
            if dt == -1.0 {
                return Err(InputError::new(name, "is −1 (MATLAB's unspecified sample time)")
                    .in_file(path)
                    .hint("save the controller with its sample time in seconds (Ts > 0), or 0 for continuous time")
                    .into());
            }
            if !(dt >= 0.0 && dt.is_finite()) {
                return Err(bad(
                    path,
                    &name,
                    format!("sample time must be >= 0 s (0: continuous), got {dt}"),
                ));
            }
            dt
        }
        Some((name, _)) => return Err(bad(path, &name, "must be one number (s)")),
    };
    let states = match states {
        Some(s) if s.len() == n => s,
        Some(s) if s.is_empty() => (1..=n).map(|i| format!("x{i}")).collect(),
        Some(s) => {
            return Err(bad(
                path,
                "states",
                format!("has {} labels for {n} states", s.len()),
            ));
        }
        None => (1..=n).map(|i| format!("x{i}")).collect(),
    };
    let fit = |m: Mat<f64>, r: usize, c: usize| {
        if m.nrows() == r && m.ncols() == c {
            m
        } else {
            Mat::zeros(r, c)
        }
    };
    Ok(StateSpace {
        a: fit(a.1, n, n),
        b: fit(b.1, n, m),
        c: fit(c.1, p, n),
        d: fit(d.1, p, m),
        dt,
        states,
        inputs,
        outputs,
    })
}

// ---------------------------------------------------------------- JSON

fn json_vars(path: &Path, bytes: &[u8]) -> Result<HashMap<String, Value>, Error> {
    let doc: serde_json::Value = serde_json::from_slice(bytes).map_err(|e| {
        Error::from(InputError {
            file: Some(path.to_path_buf()),
            location: Some((e.line(), e.column())),
            field: String::new(),
            message: format!("not JSON: {e}"),
            hint: None,
        })
    })?;
    let Some(obj) = doc.as_object() else {
        return Err(bad(
            path,
            "",
            "must be a JSON object with a, b, c, d, inputs, outputs",
        ));
    };
    let mut vars = HashMap::new();
    for (k, v) in obj {
        let value = match v {
            serde_json::Value::Number(x) => Value::Matrix {
                rows: 1,
                cols: 1,
                data: vec![x.as_f64().unwrap_or(f64::NAN)],
            },
            serde_json::Value::Array(rows)
                if rows.iter().all(|r| r.is_string()) && !rows.is_empty() =>
            {
                Value::Strings(
                    rows.iter()
                        .map(|r| r.as_str().unwrap_or("").to_string())
                        .collect(),
                )
            }
            serde_json::Value::Array(rows) => {
                // Row-major nested lists.
                let nr = rows.len();
                let mut nc = None;
                let mut data = Vec::new();
                let mut ok = true;
                for r in rows {
                    let Some(r) = r.as_array() else {
                        ok = false;
                        break;
                    };
                    if *nc.get_or_insert(r.len()) != r.len() {
                        ok = false;
                        break;
                    }
                    for x in r {
                        match x.as_f64() {
                            Some(x) => data.push(x),
                            None => ok = false,
                        }
                    }
                }
                if !ok {
                    Value::Unsupported("a ragged or non-numeric list".into())
                } else {
                    let nc = nc.unwrap_or(0);
                    // Column-major, as the MAT reader gives.
                    let cm = (0..nr * nc).map(|k| data[(k % nr) * nc + k / nr]).collect();
                    Value::Matrix {
                        rows: nr,
                        cols: nc,
                        data: cm,
                    }
                }
            }
            other => Value::Unsupported(format!("JSON {}", kind(other))),
        };
        vars.insert(k.clone(), value);
    }
    Ok(vars)
}

fn kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Object(_) => "an object",
        _ => "a value",
    }
}

// ---------------------------------------------------------------- NPZ

/// A NumPy string element: `<Un` (UTF-32) or `|Sn` (bytes), any width.
struct NpyLabel(String);

impl ndarray_npy::ReadableElement for NpyLabel {
    fn read_to_end_exact_vec<R: Read>(
        mut reader: R,
        type_desc: &py_literal::Value,
        len: usize,
    ) -> Result<Vec<Self>, ndarray_npy::ReadDataError> {
        use ndarray_npy::ReadDataError;
        let py_literal::Value::String(desc) = type_desc else {
            return Err(ReadDataError::WrongDescriptor(type_desc.clone()));
        };
        let (wide, width) = if let Some(w) = desc.strip_prefix("<U") {
            (true, w)
        } else if let Some(w) = desc.strip_prefix("|S") {
            (false, w)
        } else {
            return Err(ReadDataError::WrongDescriptor(type_desc.clone()));
        };
        let width: usize = width
            .parse()
            .map_err(|_| ReadDataError::WrongDescriptor(type_desc.clone()))?;
        let size = if wide { 4 * width } else { width };
        let mut buf = Vec::new();
        reader.read_to_end(&mut buf)?;
        if buf.len() < size * len {
            return Err(ReadDataError::MissingData);
        }
        if buf.len() > size * len {
            return Err(ReadDataError::ExtraBytes(buf.len() - size * len));
        }
        Ok((0..len)
            .map(|i| {
                let item = &buf[i * size..(i + 1) * size];
                let s: String = if wide {
                    item.chunks_exact(4)
                        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                        .take_while(|&u| u != 0)
                        .map(|u| char::from_u32(u).unwrap_or('\u{fffd}'))
                        .collect()
                } else {
                    item.iter()
                        .take_while(|&&b| b != 0)
                        .map(|&b| b as char)
                        .collect()
                };
                NpyLabel(s)
            })
            .collect())
    }
}

fn npz_vars(path: &Path, bytes: &[u8]) -> Result<HashMap<String, Value>, Error> {
    use ndarray::IxDyn;
    use ndarray_npy::NpzReader;
    let mut npz = NpzReader::new(std::io::Cursor::new(bytes))
        .map_err(|e| bad(path, "", format!("not an .npz archive: {e}")))?;
    let names = npz
        .names()
        .map_err(|e| bad(path, "", format!("unreadable .npz archive: {e}")))?;
    let mut vars = HashMap::new();
    for name in names {
        let value = if let Ok(x) = npz.by_name::<ndarray::OwnedRepr<f64>, IxDyn>(&name) {
            matrix_value(x)
        } else if let Ok(s) = npz.by_name::<ndarray::OwnedRepr<NpyLabel>, IxDyn>(&name) {
            Value::Strings(s.into_iter().map(|l| l.0).collect())
        } else if npz.by_name::<ndarray::OwnedRepr<f32>, IxDyn>(&name).is_ok() {
            Value::Unsupported(
                "a float32 array (flexwing reads float64: save it as numpy.asarray(x, dtype=float))"
                    .into(),
            )
        } else {
            Value::Unsupported(
                "an array that is neither float64 nor strings (a Python object array, \
                 dtype=object, needs pickle, which flexwing does not read)"
                    .into(),
            )
        };
        vars.insert(name, value);
    }
    Ok(vars)
}

fn matrix_value(x: ndarray::ArrayD<f64>) -> Value {
    let shape = x.shape().to_vec();
    let (rows, cols) = match shape.len() {
        0 => (1, 1),
        1 => (1, shape[0]),
        2 => (shape[0], shape[1]),
        _ => return Value::Unsupported(format!("a {}-D array", shape.len())),
    };
    // A 1-D array is a row; keep column-major order.
    let data = if shape.len() == 2 {
        (0..rows * cols)
            .map(|k| x[[k % rows, k / rows].as_slice()])
            .collect()
    } else {
        x.iter().copied().collect()
    };
    Value::Matrix { rows, cols, data }
}

// ---------------------------------------------------------------- MAT (level 5)

const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT16: u32 = 3;
const MI_UINT16: u32 = 4;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_SINGLE: u32 = 7;
const MI_DOUBLE: u32 = 9;
const MI_INT64: u32 = 12;
const MI_UINT64: u32 = 13;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
const MI_UTF8: u32 = 16;
const MI_UTF16: u32 = 17;
const MI_UTF32: u32 = 18;

const MX_CELL: u8 = 1;
const MX_STRUCT: u8 = 2;
const MX_OBJECT: u8 = 3;
const MX_CHAR: u8 = 4;
const MX_SPARSE: u8 = 5;
const MX_OPAQUE: u8 = 17;

/// One data element: (type, data) and the bytes it took.
fn element(buf: &[u8], at: usize) -> Result<(u32, &[u8], usize), String> {
    let word = |k: usize| -> Result<u32, String> {
        buf.get(k..k + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .ok_or_else(|| "truncated element".to_string())
    };
    let first = word(at)?;
    if first >> 16 != 0 {
        // Small data element format: type and size packed in 4 bytes, data in the next 4.
        let (ty, n) = (first & 0xffff, (first >> 16) as usize);
        if n > 4 {
            return Err("bad small element".into());
        }
        let data = buf.get(at + 4..at + 4 + n).ok_or("truncated element")?;
        return Ok((ty, data, 8));
    }
    let n = word(at + 4)? as usize;
    let data = buf
        .get(at + 8..at + 8 + n)
        .ok_or_else(|| "truncated element".to_string())?;
    // Compressed elements are not padded; everything else is to 8 bytes.
    let taken = if first == MI_COMPRESSED {
        8 + n
    } else {
        (8 + n).next_multiple_of(8)
    };
    Ok((first, data, taken))
}

fn numbers(ty: u32, data: &[u8]) -> Result<Vec<f64>, String> {
    macro_rules! conv {
        ($t:ty, $n:expr) => {
            data.chunks_exact($n)
                .map(|c| <$t>::from_le_bytes(c.try_into().unwrap_or([0; $n])) as f64)
                .collect()
        };
    }
    Ok(match ty {
        MI_INT8 => data.iter().map(|&b| b as i8 as f64).collect(),
        MI_UINT8 => data.iter().map(|&b| b as f64).collect(),
        MI_INT16 => conv!(i16, 2),
        MI_UINT16 => conv!(u16, 2),
        MI_INT32 => conv!(i32, 4),
        MI_UINT32 => conv!(u32, 4),
        MI_SINGLE => conv!(f32, 4),
        MI_DOUBLE => conv!(f64, 8),
        MI_INT64 => conv!(i64, 8),
        MI_UINT64 => conv!(u64, 8),
        other => return Err(format!("numeric data of MAT type {other}")),
    })
}

fn chars(ty: u32, data: &[u8]) -> Result<Vec<char>, String> {
    Ok(match ty {
        MI_UTF8 => String::from_utf8_lossy(data).chars().collect(),
        MI_UINT16 | MI_UTF16 => {
            let units: Vec<u16> = data
                .chunks_exact(2)
                .map(|c| u16::from_le_bytes([c[0], c[1]]))
                .collect();
            char::decode_utf16(units)
                .map(|c| c.unwrap_or('\u{fffd}'))
                .collect()
        }
        MI_UINT8 | MI_INT8 => data.iter().map(|&b| b as char).collect(),
        MI_UINT32 | MI_UTF32 => data
            .chunks_exact(4)
            .map(|c| {
                char::from_u32(u32::from_le_bytes([c[0], c[1], c[2], c[3]])).unwrap_or('\u{fffd}')
            })
            .collect(),
        other => return Err(format!("character data of MAT type {other}")),
    })
}

/// A miMATRIX body: (name, value).
fn mat_matrix(body: &[u8], depth: usize) -> Result<(String, Value), String> {
    if depth > 8 {
        return Err("cells nested too deep".into());
    }
    if body.is_empty() {
        return Ok((String::new(), Value::Unsupported("an empty element".into())));
    }
    let (_, flags, n1) = element(body, 0)?;
    let class = *flags.first().ok_or("no array flags")?;
    let complex = flags.get(1).is_some_and(|f| f & 0x08 != 0);
    let (_, dims, n2) = element(body, n1)?;
    let dims: Vec<usize> = dims
        .chunks_exact(4)
        .map(|c| i32::from_le_bytes([c[0], c[1], c[2], c[3]]).max(0) as usize)
        .collect();
    let (_, name, n3) = element(body, n1 + n2)?;
    let name = String::from_utf8_lossy(name).into_owned();
    let mut at = n1 + n2 + n3;
    let (rows, cols) = match dims.as_slice() {
        [r, c] => (*r, *c),
        _ => {
            return Ok((
                name,
                Value::Unsupported(format!("a {}-D array", dims.len())),
            ));
        }
    };
    let unsupported = |what: &str| Ok((name.clone(), Value::Unsupported(what.into())));
    match class {
        MX_CELL => {
            let mut strings = Vec::new();
            for _ in 0..rows * cols {
                let (ty, data, taken) = element(body, at)?;
                at += taken;
                if ty != MI_MATRIX {
                    return Err("a cell that is not a matrix".into());
                }
                match mat_matrix(data, depth + 1)?.1 {
                    Value::Strings(s) if s.len() == 1 => strings.push(s[0].clone()),
                    Value::Strings(s) if s.is_empty() => strings.push(String::new()),
                    Value::Matrix { rows: 0, .. } | Value::Matrix { cols: 0, .. } => {
                        strings.push(String::new())
                    }
                    _ => return unsupported("a cell array of something else than char rows"),
                }
            }
            Ok((name, Value::Strings(strings)))
        }
        MX_CHAR => {
            let (ty, data, _) = element(body, at)?;
            let c = chars(ty, data)?;
            if c.len() != rows * cols {
                return Err(format!(
                    "char array {rows}×{cols} with {} characters",
                    c.len()
                ));
            }
            // Column-major char matrix: one string per row, trailing blanks dropped.
            let strings = (0..rows)
                .map(|i| {
                    (0..cols)
                        .map(|j| c[i + rows * j])
                        .collect::<String>()
                        .trim_end()
                        .to_string()
                })
                .collect();
            Ok((name, Value::Strings(strings)))
        }
        MX_STRUCT => unsupported("a struct"),
        MX_OBJECT | MX_OPAQUE => unsupported(
            "a MATLAB object (an ss object is not readable outside MATLAB: save A, B, C, D, \
             InputName, OutputName and Ts as variables)",
        ),
        MX_SPARSE => unsupported("a sparse matrix (save it with full())"),
        6..=15 => {
            if complex {
                return unsupported("a complex matrix");
            }
            let (ty, data, _) = element(body, at)?;
            let data = numbers(ty, data)?;
            if data.len() != rows * cols {
                return Err(format!("{rows}×{cols} matrix with {} values", data.len()));
            }
            Ok((name, Value::Matrix { rows, cols, data }))
        }
        other => unsupported(&format!("MAT class {other}")),
    }
}

fn mat_vars(path: &Path, bytes: &[u8]) -> Result<HashMap<String, Value>, Error> {
    let fail = |m: String| bad(path, "", format!("not a readable MAT-file: {m}"));
    if bytes.len() < 128 {
        return Err(fail("shorter than the 128-byte header".into()));
    }
    if bytes.starts_with(b"\x89HDF") || bytes.get(512..516) == Some(b"\x89HDF") {
        return Err(bad(path, "", "a MATLAB v7.3 (HDF5) file; not read")
            .map_hint("save it with save(..., '-v7')"));
    }
    match &bytes[126..128] {
        b"IM" => {}
        b"MI" => return Err(fail("big-endian files are not read".into())),
        _ => {
            return Err(fail(
                "no level-5 header (a MATLAB v4 file? save with save(..., '-v7'))".into(),
            ));
        }
    }
    let mut vars = HashMap::new();
    let mut at = 128;
    while at + 8 <= bytes.len() {
        let (ty, data, taken) = element(bytes, at).map_err(fail)?;
        at += taken;
        let inflated;
        let (ty, data) = if ty == MI_COMPRESSED {
            let mut z = flate2::read::ZlibDecoder::new(data);
            let mut out = Vec::new();
            z.read_to_end(&mut out)
                .map_err(|e| fail(format!("a compressed element: {e}")))?;
            inflated = out;
            let (ty, inner, _) = element(&inflated, 0).map_err(fail)?;
            (ty, inner)
        } else {
            (ty, data)
        };
        if ty != MI_MATRIX {
            continue;
        }
        let (name, value) = mat_matrix(data, 0).map_err(fail)?;
        vars.insert(name, value);
    }
    Ok(vars)
}

trait MapHint {
    fn map_hint(self, hint: &str) -> Self;
}

impl MapHint for Error {
    fn map_hint(self, hint: &str) -> Error {
        match self {
            Error::Input(mut ie) => {
                ie.hint = Some(hint.into());
                Error::Input(ie)
            }
            e => e,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> StateSpace {
        StateSpace {
            a: Mat::from_fn(2, 2, |i, j| {
                (1 + i + 3 * j) as f64 * if i == j { -1.0 } else { 0.5 }
            }),
            b: Mat::from_fn(2, 1, |i, _| 0.25 + i as f64),
            c: Mat::from_fn(3, 2, |i, j| 1e-3 * (i as f64) - j as f64),
            d: Mat::from_fn(3, 1, |i, _| i as f64 * 1.5),
            dt: 0.01,
            states: vec!["x_1".into(), "x.2".into()],
            inputs: vec!["21_phi_disp".into()],
            outputs: vec!["flap1.command".into(), "a".into(), "β".into()],
        }
    }

    /// Every format flexwing writes reads back to the same system, bit for bit (JSON too for
    /// these values; in general serde_json's parser may differ by 1 ulp).
    #[test]
    fn round_trip_of_every_export_format() {
        let dir = tempfile::tempdir().unwrap();
        let ss = sample();
        for ext in ["json", "npz", "mat"] {
            let p = dir.path().join(format!("k.{ext}"));
            super::super::write_state_space(&ss, &p, false).unwrap();
            let back = read_state_space(&p).unwrap();
            // The labels come back in the exported form ('_' for '.'), which the loop's
            // connection by `canonical_label` reads as the original.
            let exported = |l: &[String]| -> Vec<String> {
                l.iter()
                    .map(|x| crate::assembly::channels::exported_label(x))
                    .collect()
            };
            let want = StateSpace {
                states: exported(&ss.states),
                inputs: exported(&ss.inputs),
                outputs: exported(&ss.outputs),
                ..ss.clone()
            };
            assert_eq!(back, want, "{ext}");
        }
    }

    #[test]
    fn missing_labels_and_bad_shapes_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("k.json");
        std::fs::write(
            &p,
            r#"{"a": [[1]], "b": [[1]], "c": [[1]], "d": [[0]], "inputs": ["y"]}"#,
        )
        .unwrap();
        let e = read_state_space(&p).unwrap_err();
        assert!(
            matches!(&e, Error::Input(ie) if ie.field == "controller.outputs"
                && ie.message.contains("OutputName")),
            "{e}"
        );
        std::fs::write(
            &p,
            r#"{"a": [[1]], "b": [[1, 2]], "c": [[1]], "inputs": ["y"], "outputs": ["u"]}"#,
        )
        .unwrap();
        let e = read_state_space(&p).unwrap_err();
        assert!(
            matches!(&e, Error::Input(ie) if ie.field == "b" && ie.message.contains("1×2")),
            "{e}"
        );
        std::fs::write(&p, r#"{"A": [[1]], "B": [[1]], "C": [[1]], "InputName": ["y"], "OutputName": ["u"], "Ts": -1}"#).unwrap();
        let e = read_state_space(&p).unwrap_err();
        assert!(matches!(&e, Error::Input(ie) if ie.field == "Ts"), "{e}");
        std::fs::write(
            &p,
            r#"{"A": [[1]], "B": [[1]], "C": [[1]], "InputName": ["y"], "OutputName": [""]}"#,
        )
        .unwrap();
        let e = read_state_space(&p).unwrap_err();
        assert!(
            matches!(&e, Error::Input(ie) if ie.field == "controller.outputs" && ie.message.contains("empty")),
            "{e}"
        );
        // A static gain: no states.
        std::fs::write(
            &p,
            r#"{"A": [], "B": [], "C": [[]], "D": [[2]], "InputName": ["y"], "OutputName": ["u"]}"#,
        )
        .unwrap();
        let k = read_state_space(&p).unwrap();
        assert_eq!((k.n_states(), k.d[(0, 0)]), (0, 2.0));
        let m = dir.path().join("k.mat");
        std::fs::write(&m, b"not a mat file").unwrap();
        let e = read_state_space(&m).unwrap_err();
        assert!(
            matches!(&e, Error::Input(ie) if ie.message.contains("MAT-file")),
            "{e}"
        );
    }
}
