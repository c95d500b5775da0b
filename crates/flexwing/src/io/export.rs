//! A [`StateSpace`] as `.json`, `.npz` (NumPy) or `.mat` (MATLAB v7, read by `scipy.io.loadmat`),
//! chosen by the file extension. Every format holds `a`, `b`, `c`, `d` as 2-D arrays, `dt`
//! (0 for continuous time) and the label lists `states`, `inputs`, `outputs`.
//!
//! JSON: `{"a": [[…]], "b": …, "c": …, "d": …, "states": [str], "inputs": [str],
//! "outputs": [str], "dt": 0}` with row-major nested lists. NPZ: float64 arrays and unicode
//! string arrays (`<U64`). MAT: double matrices and cell arrays of char rows.

use std::io::Write;
use std::path::Path;

use faer::Mat;
use ndarray::{Array0, Array1, Array2};
use ndarray_npy::{NpzWriter, WritableElement, WriteDataError};
use serde_json::json;

use super::write_atomic_with;
use crate::error::{Error, InputError};
use crate::statespace::StateSpace;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    Json,
    Npz,
    Mat,
}

impl ExportFormat {
    pub fn from_path(path: &Path) -> Result<ExportFormat, Error> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("json") => Ok(ExportFormat::Json),
            Some("npz") => Ok(ExportFormat::Npz),
            Some("mat") => Ok(ExportFormat::Mat),
            _ => Err(InputError::new(
                "--out",
                format!(
                    "'{}': the file must end in .json, .npz or .mat",
                    path.display()
                ),
            )
            .into()),
        }
    }
}

fn rows(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// The JSON document of a state space.
pub fn to_json(ss: &StateSpace) -> serde_json::Value {
    json!({
        "a": rows(&ss.a), "b": rows(&ss.b), "c": rows(&ss.c), "d": rows(&ss.d),
        "states": ss.states, "inputs": ss.inputs, "outputs": ss.outputs, "dt": ss.dt,
    })
}

/// Label length in the NPZ unicode arrays; longer labels are refused rather than cut.
const LABEL_CHARS: usize = 64;

/// A fixed-width NumPy unicode string (`<U64`, UTF-32 little-endian).
struct NpyStr([u32; LABEL_CHARS]);

impl WritableElement for NpyStr {
    fn type_descriptor() -> py_literal::Value {
        py_literal::Value::String(format!("<U{LABEL_CHARS}"))
    }
    fn write<W: Write>(&self, mut w: W) -> Result<(), WriteDataError> {
        for c in self.0 {
            w.write_all(&c.to_le_bytes())?;
        }
        Ok(())
    }
    fn write_slice<W: Write>(slice: &[Self], mut w: W) -> Result<(), WriteDataError> {
        for s in slice {
            s.write(&mut w)?;
        }
        Ok(())
    }
}

fn npy_labels(labels: &[String]) -> Result<Array1<NpyStr>, String> {
    labels
        .iter()
        .map(|l| {
            let chars: Vec<char> = l.chars().collect();
            if chars.len() > LABEL_CHARS {
                return Err(format!(
                    "label '{l}' is longer than {LABEL_CHARS} characters"
                ));
            }
            let mut a = [0u32; LABEL_CHARS];
            for (i, c) in chars.iter().enumerate() {
                a[i] = *c as u32;
            }
            Ok(NpyStr(a))
        })
        .collect::<Result<Vec<_>, _>>()
        .map(Array1::from)
}

fn nd(m: &Mat<f64>) -> Array2<f64> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)])
}

fn write_npz(ss: &StateSpace, path: &Path) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut npz = NpzWriter::new_compressed(file);
    let e = |x: ndarray_npy::WriteNpzError| x.to_string();
    for (name, m) in [("a", &ss.a), ("b", &ss.b), ("c", &ss.c), ("d", &ss.d)] {
        npz.add_array(name, &nd(m)).map_err(e)?;
    }
    npz.add_array("dt", &Array0::from_elem((), ss.dt))
        .map_err(e)?;
    for (name, l) in [
        ("states", &ss.states),
        ("inputs", &ss.inputs),
        ("outputs", &ss.outputs),
    ] {
        npz.add_array(name, &npy_labels(l)?).map_err(e)?;
    }
    npz.finish().map_err(e)?;
    Ok(())
}

fn mat_matrix(m: &Mat<f64>) -> Result<matrw::MatVariable, String> {
    // MATLAB stores column-major.
    let data: Vec<f64> = (0..m.ncols())
        .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)]))
        .collect();
    matrw::NumericArray::new(
        vec![m.nrows(), m.ncols()],
        matrw::MatlabType::from(data),
        None,
    )
    .map(matrw::MatVariable::NumericArray)
    .map_err(|e| format!("{e:?}"))
}

fn mat_labels(labels: &[String]) -> matrw::MatVariable {
    matrw::MatVariable::from(
        labels
            .iter()
            .map(|l| matrw::MatVariable::from(l.as_str()))
            .collect::<Vec<_>>(),
    )
}

fn write_mat(ss: &StateSpace, path: &Path) -> Result<(), String> {
    let mut f = matrw::MatFile::new();
    for (name, m) in [("A", &ss.a), ("B", &ss.b), ("C", &ss.c), ("D", &ss.d)] {
        f.insert(name, mat_matrix(m)?);
    }
    f.insert("dt", matrw::MatVariable::from(ss.dt));
    f.insert("states", mat_labels(&ss.states));
    f.insert("inputs", mat_labels(&ss.inputs));
    f.insert("outputs", mat_labels(&ss.outputs));
    let p = path.to_str().ok_or("path is not UTF-8")?;
    matrw::save_matfile_v7(p, f, true).map_err(|e| format!("{e:?}"))
}

/// Writes a state space, atomically, in the format of the extension.
pub fn write_state_space(ss: &StateSpace, path: &Path, force: bool) -> Result<(), Error> {
    let format = ExportFormat::from_path(path)?;
    write_atomic_with(path, force, |tmp| match format {
        ExportFormat::Json => std::fs::write(
            tmp,
            serde_json::to_vec(&to_json(ss)).map_err(|e| e.to_string())?,
        )
        .map_err(|e| e.to_string()),
        ExportFormat::Npz => write_npz(ss, tmp),
        ExportFormat::Mat => write_mat(ss, tmp),
    })
}

/// Writes the assembled M and K (and a viscous C when given) of a structure as `.npz`, in
/// compressed-column form, atomically: `M_data`, `M_indices`, `M_indptr` (and `K_…`, `C_…`),
/// `shape` (int64 [n, n]) and `dofs` (`NODE.DOF` labels, `<U64`). In Python:
/// `scipy.sparse.csc_matrix((f["K_data"], f["K_indices"], f["K_indptr"]), shape=f["shape"])`.
pub fn write_matrices_npz(
    s: &crate::assembly::Structure,
    damping: Option<&faer::sparse::SparseColMat<usize, f64>>,
    path: &Path,
    force: bool,
) -> Result<(), Error> {
    if ExportFormat::from_path(path)? != ExportFormat::Npz {
        return Err(InputError::new(
            "--out",
            format!("'{}': sparse matrices are written as .npz", path.display()),
        )
        .into());
    }
    let labels: Vec<String> = (0..s.len()).map(|i| s.dofs.label(i)).collect();
    write_atomic_with(path, force, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|e| e.to_string())?;
        let mut npz = NpzWriter::new_compressed(file);
        let e = |x: ndarray_npy::WriteNpzError| x.to_string();
        let mut mats = vec![("M", s.mass_sparse()), ("K", s.stiffness_sparse())];
        if let Some(c) = damping {
            mats.push(("C", c.clone()));
        }
        for (name, a) in &mats {
            let (sym, val) = a.parts();
            let idx = |v: &[usize]| Array1::from_iter(v.iter().map(|&i| i as i64));
            npz.add_array(format!("{name}_data"), &Array1::from(val.to_vec()))
                .map_err(e)?;
            npz.add_array(format!("{name}_indices"), &idx(sym.row_idx()))
                .map_err(e)?;
            npz.add_array(format!("{name}_indptr"), &idx(sym.col_ptr()))
                .map_err(e)?;
        }
        let n = s.len() as i64;
        npz.add_array("shape", &Array1::from(vec![n, n]))
            .map_err(e)?;
        npz.add_array("dofs", &npy_labels(&labels)?).map_err(e)?;
        npz.finish().map_err(e)?;
        Ok(())
    })
}
