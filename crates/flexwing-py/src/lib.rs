//! `flexwing._flexwing`: the Python extension module behind the `flexwing` package.
//!
//! Glue only, as the CLI is: every call builds the library's typed options and runs the
//! library's analysis ([`flexwing::analysis`]), so Python gets the CLI's numbers. Errors: the
//! library's input errors (the CLI's exit 2) are `ValueError` with the CLI's one-line message,
//! analysis failures (exit 1) are `flexwing.AnalysisError`. Analyses run with the GIL released
//! ([`Python::detach`]). Arrays are built in Rust and handed to numpy without a copy
//! ([`IntoPyArray`] moves the buffer); faer's column-major matrices become Fortran-ordered arrays.

use std::path::{Path, PathBuf};

use numpy::ndarray::{Array1, Array2, Array3, ShapeBuilder};
use numpy::{Complex64, IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use flexwing::analysis::flutter::{FlutterAnalysis, FlutterMethod, FlutterOptions};
use flexwing::analysis::plant::{PlantAero, PlantOptions};
use flexwing::analysis::structural::{
    ChannelOptions, FrfOptions, InitialMode, ModesOptions, SimulateOptions, StateSpaceOptions,
    Structural,
};
use flexwing::analysis::{Air, mode_count};
use flexwing::model::overrides::{self, Override};
use flexwing::sweep::{Analysis, Axis, Design};

mod interrupt;

create_exception!(
    flexwing,
    AnalysisError,
    PyRuntimeError,
    "An analysis that failed (the CLI's exit code 1): no convergence, a singular system, a \
     non-finite result. Bad input raises ValueError instead."
);

/// The library's error as the Python exception of its exit code: 2 (bad input, including a
/// matrix the input makes indefinite) is `ValueError`, 1 is `AnalysisError`; the message is the
/// CLI's line after `error: `.
fn py_err(e: flexwing::Error) -> PyErr {
    if e.exit_code() == 2 {
        PyValueError::new_err(e.to_string())
    } else {
        AnalysisError::new_err(e.to_string())
    }
}

fn input_err(field: &str, message: impl Into<String>) -> PyErr {
    py_err(flexwing::InputError::new(field, message).into())
}

type Res<T> = Result<T, flexwing::Error>;

/// A faer matrix as a Fortran-ordered numpy array (one copy out of faer's padded storage, none
/// into numpy).
fn mat<'py>(py: Python<'py>, m: flexwing::faer::MatRef<'_, f64>) -> Bound<'py, PyArray2<f64>> {
    let (r, c) = (m.nrows(), m.ncols());
    let mut data = Vec::with_capacity(r * c);
    for j in 0..c {
        for i in 0..r {
            data.push(m[(i, j)]);
        }
    }
    Array2::from_shape_vec((r, c).f(), data)
        .expect("shape matches the data")
        .into_pyarray(py)
}

fn vec1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    Array1::from_vec(v).into_pyarray(py)
}

fn complex1<'py>(py: Python<'py>, v: &[flexwing::faer::c64]) -> Bound<'py, PyArray1<Complex64>> {
    Array1::from_iter(v.iter().map(|z| Complex64::new(z.re, z.im))).into_pyarray(py)
}

/// A JSON document of the library (the CLI's `--json`) as Python objects.
fn json_to_py(py: Python<'_>, value: &serde_json::Value) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| AnalysisError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// A grid argument: a `START:STOP:N[:log|:lin]` string (the CLI's syntax, parsed by `parse`)
/// or a sequence of floats.
fn grid_arg(
    v: Option<&Bound<'_, PyAny>>,
    parse: impl Fn(&str) -> Res<Vec<f64>>,
) -> PyResult<Option<Vec<f64>>> {
    match v {
        None => Ok(None),
        Some(v) if v.is_instance_of::<PyString>() => {
            parse(&v.extract::<String>()?).map(Some).map_err(py_err)
        }
        Some(v) => Ok(Some(v.extract::<Vec<f64>>()?)),
    }
}

fn air(density: Option<f64>, altitude: Option<f64>) -> PyResult<Option<Air>> {
    match (density, altitude) {
        (Some(_), Some(_)) => Err(input_err(
            "density_kg_m3",
            "give the density or the altitude, not both",
        )),
        (Some(r), None) => Ok(Some(Air::Density(r))),
        (None, Some(h)) => Ok(Some(Air::Altitude(h))),
        (None, None) => Ok(None),
    }
}

/// The conditions of a flutter boundary (`densities` or `altitudes`, as `--densities` /
/// `--altitudes`): an array, or the CLI's `START:STOP:N` (linear, within the CLI's bounds:
/// 0..10 kg/m³, the ISA range for altitudes). Every value is checked by the analysis
/// ([`Air::density_kg_m3`]).
fn conditions(
    densities: Option<&Bound<'_, PyAny>>,
    altitudes: Option<&Bound<'_, PyAny>>,
    single: bool,
) -> PyResult<Option<Vec<Air>>> {
    use flexwing::analysis::ISA_ALTITUDE_RANGE_M;
    let (field, v, lo, hi, unit) = match (densities, altitudes) {
        (Some(_), Some(_)) => {
            return Err(input_err(
                "densities",
                "give densities or altitudes, not both",
            ));
        }
        (Some(v), None) => ("densities", v, 0.0, 10.0, "kg/m³"),
        (None, Some(v)) => (
            "altitudes",
            v,
            ISA_ALTITUDE_RANGE_M.0,
            ISA_ALTITUDE_RANGE_M.1,
            "m",
        ),
        (None, None) => return Ok(None),
    };
    if single {
        return Err(py_err(
            flexwing::InputError::new(
                field,
                "a boundary sweep takes no single density or altitude",
            )
            .hint("give density/altitude for one analysis, or the sweep alone")
            .into(),
        ));
    }
    let values = grid_arg(Some(v), |t| {
        let hint = format!("START:STOP:N within {lo}..{hi}");
        let r =
            flexwing::grid::Range::parse(t, field, flexwing::grid::Spacing::Linear, false, &hint)?
                .within(field, t, lo, hi, unit)?
                .ascending(field, t, 2)?;
        if r.points > 1_000_000 {
            return Err(
                flexwing::InputError::new(field, format!("'{t}': N must be 2..=1000000"))
                    .hint(hint)
                    .into(),
            );
        }
        Ok(r.values())
    })?
    .unwrap_or_default();
    if values.is_empty() {
        return Err(input_err(field, "at least one condition"));
    }
    Ok(Some(
        values
            .into_iter()
            .map(|x| {
                if field == "densities" {
                    Air::Density(x)
                } else {
                    Air::Altitude(x)
                }
            })
            .collect(),
    ))
}

/// An optional value as a float, NaN for none (the CLI's empty CSV cell).
fn or_nan(x: Option<f64>) -> f64 {
    x.unwrap_or(f64::NAN)
}

/// A frequency response as the Python object: `h[w, out, in]`.
fn frf_result(
    py: Python<'_>,
    frf: &flexwing::frequency::Frf,
    natural_omega_rad_s: Vec<f64>,
    notes: Vec<String>,
) -> FrfResult {
    let (nw, no, ni) = (frf.omega_rad_s.len(), frf.outputs.len(), frf.inputs.len());
    let h = Array3::from_shape_fn((nw, no, ni), |(w, o, i)| {
        let z = frf.h[o][i][w];
        Complex64::new(z.re, z.im)
    });
    FrfResult {
        omega_rad_s: vec1(py, frf.omega_rad_s.clone()).unbind(),
        h: h.into_pyarray(py).unbind(),
        inputs: frf.inputs.clone(),
        outputs: frf.outputs.clone(),
        natural_omega_rad_s: vec1(py, natural_omega_rad_s).unbind(),
        notes,
    }
}

/// A time history as the Python object: `u[input, sample]`, `y[output, sample]`.
fn time_history(
    py: Python<'_>,
    h: flexwing::time::TimeHistory,
    method: &str,
    dt_s: f64,
    duration_s: f64,
    notes: Vec<String>,
) -> TimeHistory {
    let rows = |v: Vec<Vec<f64>>| {
        let (n, m) = (v.len(), v.first().map_or(0, Vec::len));
        Array2::from_shape_vec((n, m), v.into_iter().flatten().collect())
            .expect("rows of equal length")
    };
    TimeHistory {
        t_s: vec1(py, h.t_s).unbind(),
        u: rows(h.u).into_pyarray(py).unbind(),
        y: rows(h.y).into_pyarray(py).unbind(),
        inputs: h.inputs,
        outputs: h.outputs,
        method: method.to_string(),
        dt_s,
        duration_s,
        notes,
    }
}

/// A library flutter result as the Python object (the arrays on the analysis's speed grid).
fn flutter_result(
    py: Python<'_>,
    analysis: &FlutterAnalysis,
    r: &flexwing::analysis::flutter::FlutterResult,
) -> PyResult<FlutterResult> {
    let json = serde_json::to_value(r).unwrap_or_default();
    let sweep = &r.sweep;
    let branches: Vec<Branch> = sweep
        .branches
        .iter()
        .map(|b| Branch {
            number: b.mode + 1,
            label: b.label.clone(),
            speed_m_s: vec1(py, b.speed_m_s.clone()).unbind(),
            omega_rad_s: vec1(py, b.omega_rad_s.clone()).unbind(),
            damping: vec1(py, b.damping.clone()).unbind(),
            k: vec1(py, b.k.clone()).unbind(),
        })
        .collect();
    let grid = analysis.speeds_m_s().to_vec();
    // One (branch, speed) table when every branch is on the analysis's speed grid (p-k and
    // state space); the k method's branches each have their own speeds.
    let common = sweep.branches.iter().all(|b| b.speed_m_s == grid);
    let table = |f: &dyn Fn(&flexwing::aero::Branch) -> &Vec<f64>| {
        common.then(|| {
            let nb = sweep.branches.len();
            Array2::from_shape_fn((nb, grid.len()), |(b, s)| f(&sweep.branches[b])[s])
                .into_pyarray(py)
                .unbind()
        })
    };
    let points = json_to_py(py, &json["flutter"])?;
    Ok(FlutterResult {
        method: r.method.name().to_string(),
        density_kg_m3: r.density_kg_m3,
        speeds: vec1(py, grid.clone()).unbind(),
        damping: table(&|b| &b.damping),
        omega: table(&|b| &b.omega_rad_s),
        k: table(&|b| &b.k),
        branch_labels: sweep.branches.iter().map(|b| b.label.clone()).collect(),
        branches: branches
            .into_iter()
            .map(|b| Py::new(py, b))
            .collect::<PyResult<_>>()?,
        flutter: points,
        divergence: r.divergence_m_s,
        status: sweep.status().to_string(),
        stable_everywhere: sweep.stable_everywhere(),
        findings: sweep.findings.iter().map(|f| f.message()).collect(),
        warnings: r.warnings.clone(),
        json: json_to_py(py, &json)?,
    })
}

/// A validated case: the case table and text it came from (so `with_set` edits it as `--set`
/// does) and the model built from them.
#[pyclass(frozen, module = "flexwing")]
struct Model {
    table: toml::Table,
    text: String,
    file: Option<PathBuf>,
    sets: Vec<Override>,
    model: flexwing::model::Model,
}

impl Model {
    fn build(
        table: toml::Table,
        text: String,
        file: Option<PathBuf>,
        sets: Vec<Override>,
    ) -> PyResult<Model> {
        let model =
            overrides::model_from_table(&table, &text, file.as_deref(), &sets).map_err(py_err)?;
        Ok(Model {
            table,
            text,
            file,
            sets,
            model,
        })
    }
    fn structural(&self, inputs: Vec<String>, outputs: Vec<String>) -> Res<Structural> {
        Structural::new(self.model.clone(), &ChannelOptions { inputs, outputs })
    }
    /// A case-field error found after loading, located in the case file (as the CLI does).
    fn locate(&self, e: flexwing::Error) -> flexwing::Error {
        match (e, &self.file) {
            (flexwing::Error::Input(mut i), Some(path))
                if i.file.is_none() && (i.field.contains('.') || i.field.contains('[')) =>
            {
                i.location = flexwing::model::case::locate(&self.text, &i.field);
                i.file = Some(path.clone());
                flexwing::Error::Input(i)
            }
            (e, _) => e,
        }
    }
}

#[pymethods]
impl Model {
    /// Model.load(path) -> Model
    ///
    /// Reads and validates a case file (TOML), as `flexwing CMD PATH` does.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Model> {
        let (table, text) = overrides::case_table(Some(&path)).map_err(py_err)?;
        Model::build(table, text, Some(path), Vec::new())
    }

    /// Model.from_toml(text) -> Model
    ///
    /// Validates a case given as TOML text.
    #[staticmethod]
    fn from_toml(text: String) -> PyResult<Model> {
        let table = flexwing::model::case::parse_table(&text, None).map_err(py_err)?;
        Model::build(table, text, None, Vec::new())
    }

    /// Model.paper_wing() -> Model
    ///
    /// The built-in wing of the paper (the CLI's case when no file is given).
    #[staticmethod]
    fn paper_wing() -> PyResult<Model> {
        let (table, text) = overrides::case_table(None).map_err(py_err)?;
        Model::build(table, text, None, Vec::new())
    }

    /// with_set(path, value) -> Model
    ///
    /// A copy with one numeric case-file value edited, as `--set PATH=VALUE` (lists numbered
    /// from 1: `segment.1.EI`). Edits accumulate over calls.
    fn with_set(&self, path: String, value: f64) -> PyResult<Model> {
        let mut sets = self.sets.clone();
        sets.push(Override { path, value });
        Model::build(
            self.table.clone(),
            self.text.clone(),
            self.file.clone(),
            sets,
        )
    }

    /// The case's title.
    #[getter]
    fn title(&self) -> String {
        self.model.title.clone()
    }

    /// The `with_set` edits so far, as (path, value) pairs.
    #[getter]
    fn sets(&self) -> Vec<(String, f64)> {
        self.sets
            .iter()
            .map(|o| (o.path.clone(), o.value))
            .collect()
    }

    /// The case file this model was read from (None for text or the built-in wing).
    #[getter]
    fn file(&self) -> Option<PathBuf> {
        self.file.clone()
    }

    /// The case text (TOML) before the `with_set` edits.
    #[getter]
    fn text(&self) -> String {
        self.text.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "flexwing.Model({:?}, {} nodes, span {} m)",
            self.model.title,
            self.model.node_count(),
            self.model.span_m()
        )
    }

    /// modes(count=None, solver="auto", inverse="auto", shift_hz=0.0, tol=1e-12) -> ModesResult
    ///
    /// Natural frequencies and mass-normalised mode shapes (`flexwing modes`).
    #[pyo3(signature = (count=None, solver="auto", inverse="auto", shift_hz=0.0, tol=1e-12))]
    fn modes(
        &self,
        py: Python<'_>,
        count: Option<usize>,
        solver: &str,
        inverse: &str,
        shift_hz: f64,
        tol: f64,
    ) -> PyResult<ModesResult> {
        use flexwing::modal::{InverseOperator, Solver};
        let options = ModesOptions {
            count,
            solver: match solver {
                "auto" => Solver::Auto,
                "dense" => Solver::Dense,
                "lanczos" => Solver::Lanczos,
                s => {
                    return Err(input_err(
                        "solver",
                        format!("'{s}': expected auto, dense or lanczos"),
                    ));
                }
            },
            inverse: match inverse {
                "auto" => InverseOperator::Auto,
                "statics" => InverseOperator::Statics,
                "factor" => InverseOperator::Factorization,
                s => {
                    return Err(input_err(
                        "inverse",
                        format!("'{s}': expected auto, statics or factor"),
                    ));
                }
            },
            shift_hz,
            tol,
        };
        let (r, dofs) = py
            .detach(|| {
                let st = self.structural(Vec::new(), Vec::new())?;
                let r = st.modes(&options)?;
                let d = &st.structure().dofs;
                let dofs: Vec<String> = (0..d.len()).map(|e| d.label(e)).collect();
                Ok((r, dofs))
            })
            .map_err(py_err)?;
        let m = &r.modes;
        let mut notes: Vec<String> = r.notes.iter().map(|n| n.message()).collect();
        notes.extend(r.warning.clone());
        Ok(ModesResult {
            omega_rad_s: vec1(py, m.omega_rad_s.clone()).unbind(),
            f_hz: vec1(py, m.f_hz()).unbind(),
            names: m.names.clone(),
            labels: m.labels.iter().map(|l| l.as_str().to_string()).collect(),
            shapes: mat(py, m.shapes()).unbind(),
            dofs,
            bending_fraction: vec1(py, m.bending_fraction.clone()).unbind(),
            torsion_fraction: vec1(py, m.torsion_fraction.clone()).unbind(),
            bending_fraction_coupled: vec1(py, r.coupled_fractions.iter().map(|c| c.0).collect())
                .unbind(),
            torsion_fraction_coupled: vec1(py, r.coupled_fractions.iter().map(|c| c.1).collect())
                .unbind(),
            residuals: vec1(py, m.residuals.clone()).unbind(),
            solver: m.solver.describe().to_string(),
            warnings: m.warnings.clone(),
            notes,
            result: r,
        })
    }

    /// frf(inputs=None, outputs=None, omega=None, modes=None, static_correction=None, speed=None, density=None) -> FrfResult
    ///
    /// Frequency response H(iω) of the structure (`flexwing frf`). `omega` (rad/s): an array or
    /// the CLI's `START:STOP:N[:log|:lin]` string [default: ω₁/10 to 1.5·ω₈, 2000 log points].
    /// Channels as the CLI's `--input NODE.DOF` / `--output NODE.DOF[.disp|.vel|.acc]`.
    /// `static_correction` (structure only) [default: True].
    ///
    /// With `speed` (m/s): the response of the aeroservoelastic plant at that speed and
    /// `density` (kg/m³) [default: the case's] instead (`frf --speed`); channels then also
    /// take flapN, gust, root.bending_moment, root.torque; `modes`: the plant's basis
    /// [default 10].
    #[pyo3(signature = (inputs=None, outputs=None, omega=None, modes=None, static_correction=None, speed=None, density=None))]
    fn frf(
        &self,
        py: Python<'_>,
        inputs: Option<Vec<String>>,
        outputs: Option<Vec<String>>,
        omega: Option<&Bound<'_, PyAny>>,
        modes: Option<usize>,
        static_correction: Option<bool>,
        speed: Option<f64>,
        density: Option<f64>,
    ) -> PyResult<FrfResult> {
        let grid = grid_arg(omega, |g| {
            flexwing::frequency::parse_grid(g, "omega_rad_s").map_err(Into::into)
        })?;
        if let Some(u) = speed {
            if static_correction.is_some() {
                return Err(input_err(
                    "static_correction",
                    "applies to the structure's response only (not with speed)",
                ));
            }
            let options = PlantOptions {
                air: density.map(Air::Density),
                modes,
                inputs: inputs.unwrap_or_default(),
                outputs: outputs.unwrap_or_default(),
                ..PlantOptions::new(u)
            };
            // As `frf --speed`: the plant, then H(iω) = C (iωI − A)⁻¹ B + D on the grid.
            let (frf, natural) = py
                .detach(|| {
                    let p = flexwing::analysis::plant::plant(&self.model, &options)
                        .map_err(|e| self.locate(e))?;
                    let omega = match grid {
                        Some(g) => g,
                        None => flexwing::analysis::structural::default_omega_grid(
                            &p.modes,
                            flexwing::analysis::structural::DEFAULT_FRF_POINTS,
                        )?,
                    };
                    let frf = flexwing::frequency::from_state_space(&p.state_space, &omega)?;
                    Res::Ok((frf, p.modes.omega_rad_s.clone()))
                })
                .map_err(py_err)?;
            return Ok(frf_result(py, &frf, natural, Vec::new()));
        }
        if density.is_some() {
            return Err(input_err(
                "density_kg_m3",
                "applies with speed only (the plant's FRF)",
            ));
        }
        let options = FrfOptions {
            omega_rad_s: grid,
            modes,
            static_correction: static_correction.unwrap_or(true),
        };
        let r = py
            .detach(|| {
                let st =
                    self.structural(inputs.unwrap_or_default(), outputs.unwrap_or_default())?;
                st.frf(&options, None).map_err(|e| self.locate(e))
            })
            .map_err(py_err)?;
        Ok(frf_result(
            py,
            &r.frf,
            r.modes.omega_rad_s.clone(),
            r.notes.iter().map(|n| n.message()).collect(),
        ))
    }

    /// statespace(inputs=None, outputs=None, modes=None, static_correction=False, discrete=None) -> StateSpace
    ///
    /// The structure's (A, B, C, D) with labelled states, inputs and outputs (`flexwing
    /// statespace`): physical coordinates, or modal over the lowest `modes`; `discrete`: a
    /// sample time (s) for a zero-order-hold discretization.
    #[pyo3(signature = (inputs=None, outputs=None, modes=None, static_correction=false, discrete=None))]
    fn statespace(
        &self,
        py: Python<'_>,
        inputs: Option<Vec<String>>,
        outputs: Option<Vec<String>>,
        modes: Option<usize>,
        static_correction: bool,
        discrete: Option<f64>,
    ) -> PyResult<StateSpace> {
        let options = StateSpaceOptions {
            modes,
            static_correction,
            discrete_dt_s: discrete,
            hold: flexwing::time::Hold::Zoh,
        };
        let r = py
            .detach(|| {
                options.check()?;
                let st =
                    self.structural(inputs.unwrap_or_default(), outputs.unwrap_or_default())?;
                st.state_space(&options).map_err(|e| self.locate(e))
            })
            .map_err(py_err)?;
        let notes = r.notes.iter().map(|n| n.message()).collect();
        Ok(StateSpace::new(py, &r.state_space, None, notes))
    }

    /// flutter(method="pk", speeds=None, density=None, altitude=None, modes=None, theory="unsteady", densities=None, altitudes=None) -> FlutterResult | FlutterBoundary
    ///
    /// Flutter and divergence (`flexwing flutter`): `method` pk, k or statespace; `speeds`
    /// (m/s, ascending): an array or the CLI's `START:STOP:N` [default: the case's
    /// `aero.speed_min/max/count`]; `density` (kg/m³) or ISA `altitude` (m) [default: the
    /// case's]; strip `theory` unsteady, quasi-steady or steady.
    ///
    /// With `densities` (kg/m³) or ISA `altitudes` (m), an array or the CLI's `START:STOP:N`
    /// (`--densities`, `--altitudes`): the flutter boundary, one analysis per condition, as a
    /// FlutterBoundary (the CLI's `--json`/`--csv` of the sweep).
    #[pyo3(signature = (method="pk", speeds=None, density=None, altitude=None, modes=None, theory="unsteady", densities=None, altitudes=None))]
    fn flutter(
        &self,
        py: Python<'_>,
        method: &str,
        speeds: Option<&Bound<'_, PyAny>>,
        density: Option<f64>,
        altitude: Option<f64>,
        modes: Option<usize>,
        theory: &str,
        densities: Option<&Bound<'_, PyAny>>,
        altitudes: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        use flexwing::aero::Theory;
        let method = match method {
            "pk" => FlutterMethod::Pk,
            "k" => FlutterMethod::K,
            "statespace" => FlutterMethod::Statespace,
            m => {
                return Err(input_err(
                    "method",
                    format!("'{m}': expected pk, k or statespace"),
                ));
            }
        };
        let theory = match theory {
            "unsteady" => Theory::Unsteady,
            "quasi-steady" | "quasi_steady" => Theory::QuasiSteady,
            "steady" => Theory::Steady,
            t => {
                return Err(input_err(
                    "theory",
                    format!("'{t}': expected unsteady, quasi-steady or steady"),
                ));
            }
        };
        let speeds_m_s = grid_arg(speeds, |t| {
            let r = flexwing::grid::Range::parse(
                t,
                "speeds_m_s",
                flexwing::grid::Spacing::Linear,
                false,
                "START:STOP:N",
            )?
            .ascending("speeds_m_s", t, 2)?;
            Ok(r.values())
        })?;
        let conditions = conditions(
            densities,
            altitudes,
            density.is_some() || altitude.is_some(),
        )?;
        let options = FlutterOptions {
            method,
            theory,
            modes,
            speeds_m_s,
            air: air(density, altitude)?,
            ..FlutterOptions::default()
        };
        if let Some(conditions) = conditions {
            let (analysis, b) = interrupt::detach(py, || {
                let analysis = FlutterAnalysis::new(&self.model, &options)?;
                let b = analysis.boundary(&conditions, &|| {})?;
                Ok((analysis, b))
            })?;
            return Ok(Py::new(py, FlutterBoundary::new(py, &analysis, &b)?)?.into_any());
        }
        let (analysis, r) = py
            .detach(|| {
                if let Some(a) = options.air {
                    a.density_kg_m3()?;
                }
                let analysis = FlutterAnalysis::new(&self.model, &options)?;
                let r = analysis.run()?;
                Ok((analysis, r))
            })
            .map_err(py_err)?;
        Ok(Py::new(py, flutter_result(py, &analysis, &r)?)?.into_any())
    }

    /// plant(speed, density=None, altitude=None, modes=None, inputs=None, outputs=None, aero=None, lags=None, k_max=None, discrete=None) -> StateSpace
    ///
    /// The aeroservoelastic plant at one flight condition (`flexwing ase`): structure,
    /// unsteady aerodynamics (by default the plant the case's theory builds: Jones' lags per
    /// strip for strip theory, Roger's fit of the doublet-lattice table; or `aero="jones"`,
    /// `"roger"`, `"karpel"` by name; `lags`/`k_max` alone ask for Roger's fit), flap actuator
    /// and gust, as a StateSpace with its `poles`.
    #[pyo3(signature = (speed, density=None, altitude=None, modes=None, inputs=None, outputs=None, aero=None, lags=None, k_max=None, discrete=None))]
    fn plant(
        &self,
        py: Python<'_>,
        speed: f64,
        density: Option<f64>,
        altitude: Option<f64>,
        modes: Option<usize>,
        inputs: Option<Vec<String>>,
        outputs: Option<Vec<String>>,
        aero: Option<&str>,
        lags: Option<Vec<f64>>,
        k_max: Option<f64>,
        discrete: Option<f64>,
    ) -> PyResult<StateSpace> {
        use flexwing::analysis::plant::{ROGER_DEFAULT_K_MAX, ROGER_DEFAULT_LAGS};
        let fit_given = lags.is_some() || k_max.is_some();
        let aero = aero.unwrap_or(if fit_given { "roger" } else { "default" });
        let aerodynamics = match aero {
            "default" => PlantAero::Default,
            "jones" => {
                for (field, given) in [("lags", lags.is_some()), ("k_max", k_max.is_some())] {
                    if given {
                        return Err(input_err(field, "applies to aero=\"roger\" only"));
                    }
                }
                PlantAero::Jones
            }
            "roger" => PlantAero::Roger {
                lags: lags.unwrap_or_else(|| ROGER_DEFAULT_LAGS.to_vec()),
                k_max: k_max.unwrap_or(ROGER_DEFAULT_K_MAX),
            },
            "karpel" => PlantAero::Karpel {
                lags: lags.unwrap_or_else(|| ROGER_DEFAULT_LAGS.to_vec()),
                k_max: k_max.unwrap_or(ROGER_DEFAULT_K_MAX),
            },
            a => {
                return Err(input_err(
                    "aerodynamics",
                    format!("'{a}': expected default, jones, roger or karpel"),
                ));
            }
        };
        let options = PlantOptions {
            air: air(density, altitude)?,
            modes,
            inputs: inputs.unwrap_or_default(),
            outputs: outputs.unwrap_or_default(),
            aerodynamics,
            discrete_dt_s: discrete,
            ..PlantOptions::new(speed)
        };
        let p = py
            .detach(|| {
                flexwing::analysis::plant::plant(&self.model, &options).map_err(|e| self.locate(e))
            })
            .map_err(py_err)?;
        let mut notes = Vec::new();
        notes.extend(p.warnings.iter().map(|w| format!("warning: {w}")));
        if let Some(fit) = p.rfa.as_ref().filter(|f| f.roger_states.is_some()) {
            notes.push(format!(
                "Karpel minimum-state fit over k = 0..{}: {} lags, {} lag states (Roger: {}), max error {:.3e} of max |Q|, {} iterations",
                fit.k_max,
                fit.lags.len(),
                fit.states,
                fit.roger_states.unwrap_or(0),
                fit.max_rel_error,
                fit.iterations
            ));
        }
        if let Some(fit) = &p.roger_fit {
            notes.push(format!(
                "Roger fit over k = 0..{}: {} lags, max error {:.3e} of max |Q|",
                fit.k_max,
                fit.lags.len(),
                fit.max_rel_error
            ));
        }
        let extra = PlantExtra {
            poles: complex1(py, &p.poles).unbind(),
            unstable_poles: p.unstable_poles,
            speed_m_s: p.speed_m_s,
            density_kg_m3: p.density_kg_m3,
        };
        Ok(StateSpace::new(py, &p.state_space, Some(extra), notes))
    }

    /// simulate(inputs, signals, outputs=None, dt=1e-3, duration=None, method="zoh", modes=None, initial_mode=None, speed=None, density=None) -> TimeHistory
    ///
    /// Time response of the structure (`flexwing simulate`): one signal per input in the
    /// CLI's grammar (`chirp:0:25:10`, `sine:F[:A[:PHASE]]`, `step:A[:T0]`, …); `method` zoh,
    /// foh or newmark; `initial_mode` "K[:AMPLITUDE]" or (K, amplitude).
    ///
    /// With `speed` (m/s): the aeroservoelastic plant at that speed and `density` (kg/m³)
    /// [default: the case's], from rest, by zoh or foh (`simulate --speed`); inputs then also
    /// take flapN (flap command, rad) and gust (m/s), outputs flapN, root.bending_moment,
    /// root.torque; the case's actuator limits make it the saturated (nonlinear) ZOH run.
    #[pyo3(signature = (inputs, signals, outputs=None, dt=1e-3, duration=None, method="zoh", modes=None, initial_mode=None, speed=None, density=None))]
    fn simulate(
        &self,
        py: Python<'_>,
        inputs: Vec<String>,
        signals: Vec<String>,
        outputs: Option<Vec<String>>,
        dt: f64,
        duration: Option<f64>,
        method: &str,
        modes: Option<usize>,
        initial_mode: Option<&Bound<'_, PyAny>>,
        speed: Option<f64>,
        density: Option<f64>,
    ) -> PyResult<TimeHistory> {
        if speed.is_none() && density.is_some() {
            return Err(input_err(
                "density_kg_m3",
                "applies with speed only (the plant)",
            ));
        }
        if speed.is_some() && initial_mode.is_some() {
            return Err(input_err("initial_mode", "not available with speed"));
        }
        use flexwing::analysis::structural::Method;
        let method = match method {
            "zoh" => Method::Zoh,
            "foh" => Method::Foh,
            "newmark" => Method::Newmark,
            m => {
                return Err(input_err(
                    "method",
                    format!("'{m}': expected zoh, foh or newmark"),
                ));
            }
        };
        let parsed: Vec<flexwing::time::Signal> = signals
            .iter()
            .map(|s| flexwing::time::Signal::parse(s, "signals"))
            .collect::<Result<_, _>>()
            .map_err(py_err)?;
        let initial_mode = match initial_mode {
            None => None,
            Some(v) if v.is_instance_of::<PyString>() => {
                let text: String = v.extract()?;
                let (k, amp) = text.split_once(':').unwrap_or((&text, "1"));
                let bad = || input_err("initial_mode", format!("'{text}' is not K[:AMPLITUDE]"));
                Some(InitialMode {
                    mode: k.parse().map_err(|_| bad())?,
                    amplitude: amp.parse().map_err(|_| bad())?,
                })
            }
            Some(v) => {
                let (mode, amplitude): (usize, f64) = v.extract()?;
                Some(InitialMode { mode, amplitude })
            }
        };
        let options = SimulateOptions {
            method,
            dt_s: dt,
            duration_s: duration,
            signals: parsed,
            initial_mode,
            modes,
        };
        // A signal's error names it as written ('chirp:0:25:10'), as the CLI does.
        let steps = |options: &SimulateOptions| {
            options.steps(inputs.len()).map_err(|e| match e {
                flexwing::Error::Input(mut i) => {
                    for (j, text) in signals.iter().enumerate() {
                        if let Some(rest) = i.message.strip_prefix(&format!("signal {}: ", j + 1)) {
                            i.message = format!("'{text}': {rest}");
                            break;
                        }
                    }
                    flexwing::Error::Input(i)
                }
                e => e,
            })
        };
        if let Some(u) = speed {
            use flexwing::analysis::structural::Method as M;
            let hold = match options.method {
                M::Zoh => flexwing::time::Hold::Zoh,
                M::Foh => flexwing::time::Hold::Foh,
                M::Newmark => {
                    return Err(input_err(
                        "method",
                        "the aeroservoelastic plant is simulated by zoh or foh",
                    ));
                }
            };
            let plant_options = PlantOptions {
                air: density.map(Air::Density),
                modes,
                inputs: inputs.clone(),
                outputs: outputs.clone().unwrap_or_default(),
                ..PlantOptions::new(u)
            };
            let (sim, n) = interrupt::detach(py, || {
                let n = steps(&options)?;
                let p = flexwing::analysis::plant::plant(&self.model, &plant_options)
                    .map_err(|e| self.locate(e))?;
                let sim = flexwing::analysis::plant::simulate(
                    &self.model,
                    &p,
                    dt,
                    hold,
                    &options.signals,
                    n.steps,
                )?;
                Res::Ok((sim, n))
            })?;
            let label = match (hold, sim.saturated) {
                (_, true) => "zoh, saturated actuator",
                (flexwing::time::Hold::Zoh, false) => "zoh",
                (flexwing::time::Hold::Foh, false) => "foh",
            };
            let notes = if sim.saturated {
                vec![
                    "actuator limits active: nonlinear simulation (saturated flap angle and rate)"
                        .to_string(),
                ]
            } else {
                Vec::new()
            };
            return Ok(time_history(
                py,
                sim.history,
                label,
                dt,
                n.duration_s,
                notes,
            ));
        }
        let r = interrupt::detach(py, || {
            steps(&options)?;
            let st = self.structural(inputs.clone(), outputs.unwrap_or_default())?;
            st.simulate(&options, &mut || {})
                .map_err(|e| self.locate(e))
        })?;
        Ok(time_history(
            py,
            r.history,
            r.method.label(),
            r.dt_s,
            r.duration_s,
            r.notes.iter().map(|n| n.message()).collect(),
        ))
    }

    /// matrices(sparse=True) -> Matrices
    ///
    /// The assembled mass M, stiffness K and viscous damping C (`flexwing matrices`; the
    /// clamped root's DoFs removed), rows and columns labelled by `dofs`. `sparse=True`:
    /// `scipy.sparse.csc_matrix` (needs scipy), as `scipy.sparse.load_npz` reads the CLI's
    /// `FILE_M.npz`; `sparse=False`: dense Fortran-ordered arrays. C follows the case's
    /// `[damping]` (0 for none, a₀M + a₁K, or the modal M Φ diag(2ζω) Φᵀ M); None for
    /// structural (hysteretic) damping, which has no viscous C: `structural_damping_g` holds g.
    #[pyo3(signature = (sparse=true))]
    fn matrices(&self, py: Python<'_>, sparse: bool) -> PyResult<Matrices> {
        let (s, damping) = py
            .detach(|| {
                let s = flexwing::assembly::assemble(&self.model);
                let d = flexwing::damping::damping_matrix(&s, &self.model.damping)?;
                Res::Ok((s, d))
            })
            .map_err(py_err)?;
        let n = s.len();
        let csc = |a: flexwing::faer::sparse::SparseColMat<usize, f64>| -> PyResult<Py<PyAny>> {
            let (sym, val) = a.parts();
            let nnz = val.len();
            let idx = |v: &[usize]| Array1::from_iter(v.iter().map(|&i| i as i64)).into_pyarray(py);
            let parts = (
                vec1(py, val.to_vec()),
                idx(&sym.row_idx()[..nnz]),
                idx(sym.col_ptr()),
            );
            let kw = PyDict::new(py);
            kw.set_item("shape", (n, n))?;
            Ok(py
                .import("scipy.sparse")?
                .call_method("csc_matrix", (parts,), Some(&kw))?
                .unbind())
        };
        let dense =
            |a: flexwing::faer::MatRef<'_, f64>| -> Py<PyAny> { mat(py, a).into_any().unbind() };
        let (m, k) = if sparse {
            (csc(s.mass_sparse())?, csc(s.stiffness_sparse())?)
        } else {
            (dense(s.mass()), dense(s.stiffness()))
        };
        let (c, g) = match &damping {
            flexwing::damping::DampingMatrix::Viscous(c) => {
                let d = dense(c.as_ref());
                let c = if sparse {
                    py.import("scipy.sparse")?
                        .call_method1("csc_matrix", (d,))?
                        .unbind()
                } else {
                    d
                };
                (Some(c), None)
            }
            flexwing::damping::DampingMatrix::Hysteretic { g } => (None, Some(*g)),
        };
        Ok(Matrices {
            m,
            k,
            c,
            structural_damping_g: g,
            dofs: (0..n).map(|e| s.dofs.label(e)).collect(),
            damping: self.model.damping.describe(),
        })
    }

    /// aero(modes=None, aic=False) -> AeroTables
    ///
    /// The doublet-lattice data of a case with `theory = "dlm"` (`flexwing aero`): the boxes,
    /// Q_hh(k) per unit dynamic pressure in the modal basis of `modes` (plus the flap
    /// columns), and with `aic` the box-level Q_jj(k).
    #[pyo3(signature = (modes=None, aic=false))]
    fn aero(&self, py: Python<'_>, modes: Option<usize>, aic: bool) -> PyResult<AeroTables> {
        use flexwing::analysis::aero_tables::{AeroTablesOptions, aero_tables};
        let t = py
            .detach(|| {
                aero_tables(&self.model, &AeroTablesOptions { modes, aic })
                    .map_err(|e| self.locate(e))
            })
            .map_err(py_err)?;
        let stack = |mats: &[flexwing::faer::Mat<flexwing::faer::c64>]| {
            let (r, c) = mats.first().map_or((0, 0), |m| (m.nrows(), m.ncols()));
            Array3::from_shape_fn((mats.len(), r, c), |(k, i, j)| {
                let z = mats[k][(i, j)];
                Complex64::new(z.re, z.im)
            })
            .into_pyarray(py)
            .unbind()
        };
        // The file's fields by the file's names (`flexwing aero --out`), as numpy arrays.
        let fields = PyDict::new(py);
        for (name, field) in &flexwing::io::dataset::aero_dataset(&t).fields {
            use flexwing::io::dataset::Field;
            match field {
                Field::Array { shape, data } => {
                    let a = vec1(py, data.clone()).call_method1("reshape", (shape.clone(),))?;
                    fields.set_item(name, a)?;
                }
                Field::Labels(l) => fields.set_item(name, l.clone())?,
                Field::Scalar(x) => fields.set_item(name, *x)?,
            }
        }
        Ok(AeroTables {
            mach: t.mach,
            b_ref_m: t.b_ref_m,
            root: t.root.to_string(),
            k: vec1(py, t.k.clone()).unbind(),
            coordinates: t.coordinates.clone(),
            omega_rad_s: vec1(py, t.omega_rad_s.clone()).unbind(),
            boxes: t.boxes.len(),
            qhh: stack(&t.qhh),
            qjj: t.qjj.as_deref().map(stack),
            fields: fields.unbind(),
        })
    }

    /// (text, file, sets): what a sweep needs to rebuild this model on another process.
    fn _case(&self) -> (String, Option<PathBuf>, Vec<(String, f64)>) {
        (self.text.clone(), self.file.clone(), self.sets())
    }
}

/// Natural frequencies and mode shapes.
#[pyclass(frozen, module = "flexwing")]
struct ModesResult {
    /// Natural frequencies (rad/s), ascending.
    #[pyo3(get)]
    omega_rad_s: Py<PyArray1<f64>>,
    /// Natural frequencies (Hz).
    #[pyo3(get)]
    f_hz: Py<PyArray1<f64>>,
    /// `1B`, `1T`, `2B`, …: family and order.
    #[pyo3(get)]
    names: Vec<String>,
    /// bending, torsion or coupled.
    #[pyo3(get)]
    labels: Vec<String>,
    /// Mass-normalised shapes, (DoF, mode), rows labelled by `dofs`.
    #[pyo3(get)]
    shapes: Py<PyArray2<f64>>,
    /// `NODE.DOF` of each row of `shapes` (node 1 = root).
    #[pyo3(get)]
    dofs: Vec<String>,
    /// Kinetic-energy fraction in (v, θ) (the cross terms left out; docs/case-file.md).
    #[pyo3(get)]
    bending_fraction: Py<PyArray1<f64>>,
    #[pyo3(get)]
    torsion_fraction: Py<PyArray1<f64>>,
    /// The fractions with the bending–torsion coupling term, φ_bᵀ(Mφ)_b and φ_tᵀ(Mφ)_t (sum
    /// 1; can leave [0, 1] for a strongly coupled mode; docs/case-file.md).
    #[pyo3(get)]
    bending_fraction_coupled: Py<PyArray1<f64>>,
    #[pyo3(get)]
    torsion_fraction_coupled: Py<PyArray1<f64>>,
    /// Backward error ‖Kφ − ω²Mφ‖ / (‖K‖ ‖φ‖) per mode.
    #[pyo3(get)]
    residuals: Py<PyArray1<f64>>,
    /// Which eigensolver ran.
    #[pyo3(get)]
    solver: String,
    /// What the user must be told about the modes (the CLI's `warning:` lines).
    #[pyo3(get)]
    warnings: Vec<String>,
    /// The library's notes (automatic choices).
    #[pyo3(get)]
    notes: Vec<String>,
    result: flexwing::analysis::structural::ModesResult,
}

#[pymethods]
impl ModesResult {
    /// The document `flexwing modes --json` prints, as dicts and lists.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        json_to_py(py, &serde_json::to_value(&self.result).unwrap_or_default())
    }
    fn __len__(&self) -> usize {
        self.names.len()
    }
    fn __repr__(&self) -> String {
        format!(
            "flexwing.ModesResult({} modes: {})",
            self.names.len(),
            self.names.join(", ")
        )
    }
}

/// A frequency response: `h[w, out, in]` (complex) at `omega_rad_s[w]`.
#[pyclass(frozen, module = "flexwing")]
struct FrfResult {
    #[pyo3(get)]
    omega_rad_s: Py<PyArray1<f64>>,
    /// Complex (omega, output, input).
    #[pyo3(get)]
    h: Py<PyArray3<Complex64>>,
    #[pyo3(get)]
    inputs: Vec<String>,
    #[pyo3(get)]
    outputs: Vec<String>,
    /// The structure's natural frequencies (rad/s) the response was marked with.
    #[pyo3(get)]
    natural_omega_rad_s: Py<PyArray1<f64>>,
    #[pyo3(get)]
    notes: Vec<String>,
}

#[pymethods]
impl FrfResult {
    /// `numpy.asarray(frf)` is `frf.h`.
    #[pyo3(signature = (dtype=None, copy=None))]
    fn __array__<'py>(
        &self,
        py: Python<'py>,
        dtype: Option<&Bound<'py, PyAny>>,
        copy: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let h = self.h.bind(py).clone().into_any();
        let _ = copy;
        match dtype {
            Some(d) => h.call_method1("astype", (d,)),
            None => Ok(h),
        }
    }
    #[getter]
    fn shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.h.bind(py).getattr("shape")
    }
    fn __repr__(&self) -> String {
        format!(
            "flexwing.FrfResult({} -> {})",
            self.inputs.join(", "),
            self.outputs.join(", ")
        )
    }
}

struct PlantExtra {
    poles: Py<PyArray1<Complex64>>,
    unstable_poles: usize,
    speed_m_s: f64,
    density_kg_m3: f64,
}

/// x' = A x + B u, y = C x + D u (continuous, dt = 0) or x[k+1] = A x[k] + B u[k] (dt > 0).
#[pyclass(frozen, module = "flexwing")]
struct StateSpace {
    #[pyo3(get)]
    a: Py<PyArray2<f64>>,
    #[pyo3(get)]
    b: Py<PyArray2<f64>>,
    #[pyo3(get)]
    c: Py<PyArray2<f64>>,
    #[pyo3(get)]
    d: Py<PyArray2<f64>>,
    /// Sample time (s); 0 for continuous time.
    #[pyo3(get)]
    dt: f64,
    /// Labels as flexwing writes them (`5.v`, `tip.v.acc`); `to_control` exports them.
    #[pyo3(get)]
    states: Vec<String>,
    #[pyo3(get)]
    inputs: Vec<String>,
    #[pyo3(get)]
    outputs: Vec<String>,
    #[pyo3(get)]
    notes: Vec<String>,
    plant: Option<PlantExtra>,
}

impl StateSpace {
    fn new(
        py: Python<'_>,
        ss: &flexwing::statespace::StateSpace,
        plant: Option<PlantExtra>,
        notes: Vec<String>,
    ) -> StateSpace {
        StateSpace {
            a: mat(py, ss.a.as_ref()).unbind(),
            b: mat(py, ss.b.as_ref()).unbind(),
            c: mat(py, ss.c.as_ref()).unbind(),
            d: mat(py, ss.d.as_ref()).unbind(),
            dt: ss.dt,
            states: ss.states.clone(),
            inputs: ss.inputs.clone(),
            outputs: ss.outputs.clone(),
            notes,
            plant,
        }
    }
}

#[pymethods]
impl StateSpace {
    /// The plant's poles (complex); None for the structure's state space.
    #[getter]
    fn poles(&self, py: Python<'_>) -> Option<Py<PyArray1<Complex64>>> {
        self.plant.as_ref().map(|p| p.poles.clone_ref(py))
    }
    /// Poles with Re λ > 0 (plant only).
    #[getter]
    fn unstable_poles(&self) -> Option<usize> {
        self.plant.as_ref().map(|p| p.unstable_poles)
    }
    /// Flight speed (m/s) of a plant.
    #[getter]
    fn speed_m_s(&self) -> Option<f64> {
        self.plant.as_ref().map(|p| p.speed_m_s)
    }
    /// Air density (kg/m³) of a plant.
    #[getter]
    fn density_kg_m3(&self) -> Option<f64> {
        self.plant.as_ref().map(|p| p.density_kg_m3)
    }
    /// to_control() -> control.StateSpace
    ///
    /// A python-control StateSpace with the exported labels ('.' → '_', which python-control
    /// accepts; flexwing reads either form back). Needs python-control installed.
    fn to_control<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        use flexwing::assembly::channels::exported_label;
        let control = py.import("control").map_err(|e| {
            pyo3::exceptions::PyImportError::new_err(format!(
                "to_control needs python-control (pip install control): {e}"
            ))
        })?;
        let kw = PyDict::new(py);
        let ex = |v: &[String]| v.iter().map(|l| exported_label(l)).collect::<Vec<_>>();
        kw.set_item("inputs", ex(&self.inputs))?;
        kw.set_item("outputs", ex(&self.outputs))?;
        kw.set_item("states", ex(&self.states))?;
        control.call_method(
            "ss",
            (
                self.a.clone_ref(py),
                self.b.clone_ref(py),
                self.c.clone_ref(py),
                self.d.clone_ref(py),
                self.dt,
            ),
            Some(&kw),
        )
    }
    fn __repr__(&self) -> String {
        format!(
            "flexwing.StateSpace({} states, {} inputs, {} outputs, dt = {})",
            self.states.len(),
            self.inputs.len(),
            self.outputs.len(),
            self.dt
        )
    }
}

/// One flutter branch (mode), over its own speeds.
#[pyclass(frozen, module = "flexwing")]
struct Branch {
    /// 1-based mode number the branch starts from.
    #[pyo3(get)]
    number: usize,
    #[pyo3(get)]
    label: String,
    #[pyo3(get)]
    speed_m_s: Py<PyArray1<f64>>,
    #[pyo3(get)]
    omega_rad_s: Py<PyArray1<f64>>,
    /// ζ = −Re p / |p| (p-k, state space); the k method's −g/2.
    #[pyo3(get)]
    damping: Py<PyArray1<f64>>,
    /// Reduced frequency k = ω b_ref / U.
    #[pyo3(get)]
    k: Py<PyArray1<f64>>,
}

#[pymethods]
impl Branch {
    fn __repr__(&self) -> String {
        format!("flexwing.Branch({} {})", self.number, self.label)
    }
}

/// Flutter and divergence at one density.
#[pyclass(frozen, module = "flexwing")]
struct FlutterResult {
    #[pyo3(get)]
    method: String,
    #[pyo3(get)]
    density_kg_m3: f64,
    /// The analysis's speeds (m/s).
    #[pyo3(get)]
    speeds: Py<PyArray1<f64>>,
    damping: Option<Py<PyArray2<f64>>>,
    omega: Option<Py<PyArray2<f64>>>,
    k: Option<Py<PyArray2<f64>>>,
    /// Label of each branch (row of `damping`, `omega`, `k`).
    #[pyo3(get)]
    branch_labels: Vec<String>,
    #[pyo3(get)]
    branches: Vec<Py<Branch>>,
    /// The refined flutter points: dicts with speed_m_s, omega_rad_s, k, branch, label (the
    /// CLI's JSON `flutter`).
    #[pyo3(get)]
    flutter: Py<PyAny>,
    /// Static divergence speed (m/s), or None.
    #[pyo3(get)]
    divergence: Option<f64>,
    /// flutter, stable, unstable_at_lowest_speed, real_root_crossing, …
    #[pyo3(get)]
    status: String,
    #[pyo3(get)]
    stable_everywhere: bool,
    /// The sweep's findings, one sentence each.
    #[pyo3(get)]
    findings: Vec<String>,
    /// What the user must see (the CLI's `warning:` lines).
    #[pyo3(get)]
    warnings: Vec<String>,
    json: Py<PyAny>,
}

impl FlutterResult {
    fn table(&self, py: Python<'_>, t: &Option<Py<PyArray2<f64>>>) -> PyResult<Py<PyArray2<f64>>> {
        t.as_ref().map(|a| a.clone_ref(py)).ok_or_else(|| {
            AnalysisError::new_err(
                "the branches of this method have their own speeds (k method): use .branches",
            )
        })
    }
}

#[pymethods]
impl FlutterResult {
    /// Damping (branch, speed): ζ for p-k and state space, −g/2 for the k method.
    #[getter]
    fn damping(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        self.table(py, &self.damping)
    }
    /// Frequency ω (rad/s), (branch, speed).
    #[getter]
    fn omega(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        self.table(py, &self.omega)
    }
    /// Reduced frequency, (branch, speed).
    #[getter]
    fn k(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        self.table(py, &self.k)
    }
    /// The first flutter point (dict) when the status is `flutter`, else None.
    #[getter]
    fn onset<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        if self.status != "flutter" {
            return Ok(None);
        }
        let points = self.flutter.bind(py);
        Ok(if points.len()? > 0 {
            Some(points.get_item(0)?)
        } else {
            None
        })
    }
    /// The document `flexwing flutter --json` prints, as dicts and lists.
    fn to_dict(&self, py: Python<'_>) -> Py<PyAny> {
        self.json.clone_ref(py)
    }
    fn __repr__(&self) -> String {
        format!(
            "flexwing.FlutterResult({}, {} m/s flutter status {}, divergence {:?})",
            self.method, self.density_kg_m3, self.status, self.divergence
        )
    }
}

/// The flutter boundary: one flutter analysis per density or altitude (`flexwing flutter
/// --densities`/`--altitudes`). The columns are those of the CLI's `--csv`, one entry per
/// condition; NaN where the CSV cell is empty (no altitude, no flutter, no divergence: the
/// `status` says which).
#[pyclass(frozen, module = "flexwing")]
struct FlutterBoundary {
    #[pyo3(get)]
    method: String,
    #[pyo3(get)]
    density_kg_m3: Py<PyArray1<f64>>,
    /// ISA altitude (m) of each condition; NaN for a density sweep.
    #[pyo3(get)]
    altitude_m: Py<PyArray1<f64>>,
    /// The first flutter speed (m/s); NaN when the status is not `flutter`.
    #[pyo3(get)]
    flutter_speed_m_s: Py<PyArray1<f64>>,
    #[pyo3(get)]
    flutter_omega_rad_s: Py<PyArray1<f64>>,
    #[pyo3(get)]
    flutter_f_hz: Py<PyArray1<f64>>,
    #[pyo3(get)]
    flutter_k: Py<PyArray1<f64>>,
    /// Static divergence speed (m/s); NaN when none in the speed range.
    #[pyo3(get)]
    divergence_speed_m_s: Py<PyArray1<f64>>,
    /// flutter, stable, unstable_at_lowest_speed, real_root_crossing, … per condition.
    #[pyo3(get)]
    status: Vec<String>,
    /// Each condition's full result (branches included), as `flutter()` at that density.
    #[pyo3(get)]
    conditions: Vec<Py<FlutterResult>>,
    /// The modal basis's warnings, then every condition's, prefixed by its density (the CLI's
    /// `warning:` lines).
    #[pyo3(get)]
    warnings: Vec<String>,
    json: Py<PyAny>,
}

impl FlutterBoundary {
    fn new(
        py: Python<'_>,
        analysis: &FlutterAnalysis,
        b: &flexwing::analysis::flutter::FlutterBoundary,
    ) -> PyResult<FlutterBoundary> {
        let c = &b.conditions;
        let col = |f: &dyn Fn(&flexwing::analysis::flutter::FlutterResult) -> Option<f64>| {
            vec1(py, c.iter().map(|r| or_nan(f(r))).collect()).unbind()
        };
        let json = serde_json::to_value(b).unwrap_or_default();
        Ok(FlutterBoundary {
            method: b.method.name().to_string(),
            density_kg_m3: col(&|r| Some(r.density_kg_m3)),
            altitude_m: col(&|r| r.altitude_m),
            flutter_speed_m_s: col(&|r| r.flutter_onset().map(|f| f.speed_m_s)),
            flutter_omega_rad_s: col(&|r| r.flutter_onset().map(|f| f.omega_rad_s)),
            flutter_f_hz: col(&|r| {
                r.flutter_onset()
                    .map(|f| f.omega_rad_s / (2.0 * std::f64::consts::PI))
            }),
            flutter_k: col(&|r| r.flutter_onset().map(|f| f.k)),
            divergence_speed_m_s: col(&|r| r.divergence_m_s),
            status: c.iter().map(|r| r.sweep.status().to_string()).collect(),
            conditions: c
                .iter()
                .map(|r| Py::new(py, flutter_result(py, analysis, r)?))
                .collect::<PyResult<_>>()?,
            warnings: analysis
                .warnings()
                .iter()
                .cloned()
                .chain(c.iter().flat_map(|r| {
                    r.sweep
                        .warnings()
                        .into_iter()
                        .map(move |w| format!("ρ = {} kg/m³: {w}", r.density_kg_m3))
                }))
                .collect(),
            json: json_to_py(py, &json)?,
        })
    }
}

#[pymethods]
impl FlutterBoundary {
    /// The document `flexwing flutter --densities … --json` prints, as dicts and lists.
    fn to_dict(&self, py: Python<'_>) -> Py<PyAny> {
        self.json.clone_ref(py)
    }
    fn __len__(&self) -> usize {
        self.status.len()
    }
    fn __repr__(&self) -> String {
        format!(
            "flexwing.FlutterBoundary({}, {} conditions)",
            self.method,
            self.status.len()
        )
    }
}

/// A time response: `y[output, sample]` at `t_s[sample]` for `u[input, sample]`.
#[pyclass(frozen, module = "flexwing")]
struct TimeHistory {
    #[pyo3(get)]
    t_s: Py<PyArray1<f64>>,
    /// (input, sample).
    #[pyo3(get)]
    u: Py<PyArray2<f64>>,
    /// (output, sample).
    #[pyo3(get)]
    y: Py<PyArray2<f64>>,
    #[pyo3(get)]
    inputs: Vec<String>,
    #[pyo3(get)]
    outputs: Vec<String>,
    #[pyo3(get)]
    method: String,
    #[pyo3(get)]
    dt_s: f64,
    #[pyo3(get)]
    duration_s: f64,
    #[pyo3(get)]
    notes: Vec<String>,
}

#[pymethods]
impl TimeHistory {
    fn __repr__(&self) -> String {
        format!(
            "flexwing.TimeHistory({} -> {}, {} s by {})",
            self.inputs.join(", "),
            self.outputs.join(", "),
            self.duration_s,
            self.method
        )
    }
}

/// The assembled matrices of a case (`flexwing matrices`), labelled by `dofs`.
#[pyclass(frozen, module = "flexwing")]
struct Matrices {
    /// Mass M (kg, kg·m, kg·m²): scipy.sparse.csc_matrix or ndarray.
    #[pyo3(get)]
    m: Py<PyAny>,
    /// Stiffness K.
    #[pyo3(get)]
    k: Py<PyAny>,
    /// Viscous damping C; None for structural (hysteretic) damping.
    #[pyo3(get)]
    c: Option<Py<PyAny>>,
    /// The hysteretic g of structural damping (K → (1 + i g) K), else None.
    #[pyo3(get)]
    structural_damping_g: Option<f64>,
    /// `NODE.DOF` of each row and column (node 1 = root; the CLI's files write `NODE_DOF`).
    #[pyo3(get)]
    dofs: Vec<String>,
    /// The case's damping, in words.
    #[pyo3(get)]
    damping: String,
}

#[pymethods]
impl Matrices {
    fn __repr__(&self) -> String {
        format!(
            "flexwing.Matrices({} DoFs, damping {})",
            self.dofs.len(),
            self.damping
        )
    }
}

/// The doublet-lattice tables of a case (`flexwing aero`).
#[pyclass(frozen, module = "flexwing")]
struct AeroTables {
    #[pyo3(get)]
    mach: f64,
    /// Reference semichord of k = ω b_ref / U (m).
    #[pyo3(get)]
    b_ref_m: f64,
    /// `wall` or `free`: the root image of the lattice.
    #[pyo3(get)]
    root: String,
    /// Reduced frequencies of the table.
    #[pyo3(get)]
    k: Py<PyArray1<f64>>,
    /// Q_hh's rows and columns (`1B`, `1T`, …, `flap1`).
    #[pyo3(get)]
    coordinates: Vec<String>,
    /// Natural frequencies of the modal coordinates (rad/s).
    #[pyo3(get)]
    omega_rad_s: Py<PyArray1<f64>>,
    /// Number of boxes.
    #[pyo3(get)]
    boxes: usize,
    /// Q_hh(k) per unit dynamic pressure, complex (k, row, column).
    #[pyo3(get)]
    qhh: Py<PyArray3<Complex64>>,
    /// Q_jj(k), complex (k, box, box), with aic=True; else None.
    #[pyo3(get)]
    qjj: Option<Py<PyArray3<Complex64>>>,
    fields: Py<PyDict>,
}

#[pymethods]
impl AeroTables {
    /// The fields of the CLI's file (`flexwing aero --out FILE.npz`) by their names: `k`,
    /// `mach`, `b_ref_m`, `root`, `coordinates`, `omega_rad_s`, `box_corners`, …, `Qhh_re`,
    /// `Qhh_im` (and `Qjj_re`, `Qjj_im`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.fields.bind(py).copy()
    }
    fn __repr__(&self) -> String {
        format!(
            "flexwing.AeroTables({} boxes, {} coordinates, M = {})",
            self.boxes,
            self.coordinates.len(),
            self.mach
        )
    }
}

/// One sweep, planned: the case, the axes, the design's points and the analysis. What
/// `flexwing.sweep` runs in-process (rayon) or ships to Dask workers (it pickles as its
/// inputs and is rebuilt there).
#[pyclass(frozen, module = "flexwing._flexwing")]
struct SweepPlan {
    table: toml::Table,
    text: String,
    file: Option<PathBuf>,
    base: Vec<Override>,
    axes: Vec<Axis>,
    analysis: Analysis,
    explicit_modes: Option<usize>,
    design_name: String,
    samples: usize,
    seed: u64,
    points: Vec<Vec<f64>>,
    count: Option<usize>,
}

impl SweepPlan {
    /// The CSV row of point `p`; Err only for [`flexwing::Error::Interrupted`] (any other
    /// failure is the row's `error` cell).
    fn row(&self, p: usize) -> Res<Vec<String>> {
        let values = &self.points[p];
        let mut sets = self.base.clone();
        sets.extend(flexwing::sweep::overrides_at(&self.axes, values));
        let outcome =
            overrides::model_from_table(&self.table, &self.text, self.file.as_deref(), &sets)
                .and_then(|m| self.analysis.evaluate(&m));
        if let Err(flexwing::Error::Interrupted) = outcome {
            return Err(flexwing::Error::Interrupted);
        }
        let mut row = vec![p.to_string()];
        row.extend(values.iter().map(|v| v.to_string()));
        row.extend(flexwing::sweep::result_cells(&self.analysis, outcome).0);
        Ok(row)
    }
}

#[pymethods]
impl SweepPlan {
    /// SweepPlan(text, file, sets, axes, analysis, count, modes, design, samples, seed)
    ///
    /// `axes`: (path, values, log) triples; `analysis` modes or flutter; `design` grid,
    /// random or lhs. Validated as `flexwing sweep` validates its flags.
    #[new]
    #[pyo3(signature = (text, file, sets, axes, analysis, count=None, modes=None, design="grid", samples=100, seed=1))]
    fn new(
        text: String,
        file: Option<PathBuf>,
        sets: Vec<(String, f64)>,
        axes: Vec<(String, Vec<f64>, bool)>,
        analysis: &str,
        count: Option<usize>,
        modes: Option<usize>,
        design: &str,
        samples: usize,
        seed: u64,
    ) -> PyResult<SweepPlan> {
        if axes.is_empty() {
            return Err(input_err(
                "axes",
                "a sweep needs at least one axis {PATH: VALUES}",
            ));
        }
        let axes: Vec<Axis> = axes
            .into_iter()
            .map(|(path, values, log)| {
                if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
                    return Err(input_err(
                        "axis",
                        format!("'{path}': the values must be finite and at least one"),
                    ));
                }
                Ok(Axis { path, values, log })
            })
            .collect::<PyResult<_>>()?;
        let design_value = match design {
            "grid" => Design::Grid,
            "random" => Design::Random {
                count: samples,
                seed,
            },
            "lhs" => Design::LatinHypercube {
                count: samples,
                seed,
            },
            d => {
                return Err(input_err(
                    "design",
                    format!("'{d}': expected grid, random or lhs"),
                ));
            }
        };
        let stray = match analysis {
            "modes" => modes.map(|_| ("modes", "analysis=\"flutter\"", "count")),
            "flutter" => count.map(|_| ("count", "analysis=\"modes\"", "modes")),
            a => {
                return Err(input_err(
                    "analysis",
                    format!("'{a}': expected modes or flutter"),
                ));
            }
        };
        if let Some((field, owner, instead)) = stray {
            return Err(py_err(
                flexwing::InputError::new(field, format!("applies to {owner} only"))
                    .hint(format!("use {instead} with this analysis"))
                    .into(),
            ));
        }
        let analysis_value = if analysis == "modes" {
            Analysis::Modes {
                count: count.unwrap_or(6),
            }
        } else {
            Analysis::Flutter {
                modes: modes.unwrap_or(10),
            }
        };
        flexwing::sweep::count(&axes, design_value).map_err(|e| py_err(e.into()))?;
        let table = flexwing::model::case::parse_table(&text, file.as_deref()).map_err(py_err)?;
        let points = flexwing::sweep::points(&axes, design_value);
        Ok(SweepPlan {
            table,
            text,
            file,
            base: sets
                .into_iter()
                .map(|(path, value)| Override { path, value })
                .collect(),
            axes,
            analysis: analysis_value,
            explicit_modes: modes,
            design_name: design.to_string(),
            samples,
            seed,
            points,
            count,
        })
    }

    /// `point`, the axis paths, the analysis's columns, `error`: the CSV header of
    /// `flexwing sweep`.
    #[getter]
    fn header(&self) -> Vec<String> {
        let mut h = vec!["point".to_string()];
        h.extend(self.axes.iter().map(|a| a.path.clone()));
        h.extend(self.analysis.columns());
        h.push("error".into());
        h
    }

    /// The design's points, one row of axis values each.
    #[getter]
    fn points(&self) -> Vec<Vec<f64>> {
        self.points.clone()
    }

    fn __len__(&self) -> usize {
        self.points.len()
    }

    /// check() -> list[str]
    ///
    /// Fails fast as `flexwing sweep` does: point 0 is analysed first and an error there
    /// (a path that names no field, a case that cannot run the analysis, an explicit mode
    /// count the model cannot give) is raised for the whole sweep. Returns point 0's row.
    fn check(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        interrupt::detach(py, || {
            let first = self
                .points
                .first()
                .ok_or_else(|| flexwing::InputError::new("samples", "the design has no points"))?;
            let mut sets = self.base.clone();
            sets.extend(flexwing::sweep::overrides_at(&self.axes, first));
            let probe =
                overrides::model_from_table(&self.table, &self.text, self.file.as_deref(), &sets)?;
            if let (Analysis::Flutter { .. }, Some(n)) = (&self.analysis, self.explicit_modes) {
                mode_count(Some(n), &flexwing::assembly::assemble(&probe))?;
            }
            let values = self.analysis.evaluate(&probe)?;
            let mut row = vec!["0".to_string()];
            row.extend(first.iter().map(|v| v.to_string()));
            row.extend(flexwing::sweep::result_cells(&self.analysis, Ok(values)).0);
            Ok(row)
        })
    }

    /// rows(points, jobs=None) -> list[list[str]]
    ///
    /// The CSV rows of these points (a point's failure is its `error` cell, as in the CLI's
    /// file), computed in parallel on `jobs` threads [default: all cores], GIL released.
    /// Ctrl-C stops it between points: the `KeyboardInterrupt` raised carries the rows of the
    /// points that finished as its `_flexwing_rows` attribute.
    #[pyo3(signature = (points, jobs=None))]
    fn rows(
        &self,
        py: Python<'_>,
        points: Vec<usize>,
        jobs: Option<usize>,
    ) -> PyResult<Vec<Vec<String>>> {
        if let Some(&p) = points.iter().find(|&&p| p >= self.points.len()) {
            return Err(input_err(
                "points",
                format!(
                    "point {p} is not a point of this sweep ({} points)",
                    self.points.len()
                ),
            ));
        }
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let jobs = jobs.unwrap_or(cores);
        if jobs == 0 || jobs > 4 * cores {
            return Err(input_err(
                "jobs",
                format!(
                    "{jobs} worker threads: must be 1..={} (4 × the {cores} cores)",
                    4 * cores
                ),
            ));
        }
        interrupt::sweep_rows(py, &points, jobs, |p| self.row(p))
    }

    /// Pickles as its inputs; the plan is rebuilt (and validated) where it is unpickled.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let py = slf.py();
        let s = slf.get();
        let axes: Vec<(String, Vec<f64>, bool)> = s
            .axes
            .iter()
            .map(|a| (a.path.clone(), a.values.clone(), a.log))
            .collect();
        let sets: Vec<(String, f64)> = s.base.iter().map(|o| (o.path.clone(), o.value)).collect();
        let (analysis, count, modes) = match s.analysis {
            Analysis::Modes { .. } => ("modes", s.count, None),
            Analysis::Flutter { .. } => ("flutter", None, s.explicit_modes),
        };
        let args = (
            s.text.clone(),
            s.file.clone(),
            sets,
            axes,
            analysis,
            count,
            modes,
            s.design_name.clone(),
            s.samples,
            s.seed,
        )
            .into_pyobject(py)?
            .into_any();
        Ok((py.get_type::<SweepPlan>().into_any(), args))
    }
}

/// _parse_axis(path, spec) -> (path, values, log)
///
/// A sweep axis in the CLI's syntax: `V`, `A:B:N`, `A:B:N:log` or `V1,V2,…`.
#[pyfunction]
fn _parse_axis(path: &str, spec: &str) -> PyResult<(String, Vec<f64>, bool)> {
    let a = Axis::parse(&format!("{path}={spec}")).map_err(|e| py_err(e.into()))?;
    Ok((a.path, a.values, a.log))
}

/// _read_case(path) -> str: a case file's text (the library's error when unreadable).
#[pyfunction]
fn _read_case(path: PathBuf) -> PyResult<String> {
    flexwing::model::case::read_text(Path::new(&path)).map_err(py_err)
}

/// _paper_wing_text() -> str: the built-in wing's case text.
#[pyfunction]
fn _paper_wing_text() -> PyResult<String> {
    Ok(overrides::case_table(None).map_err(py_err)?.1)
}

/// _modes_loop(n) -> float: seconds for `n` paper-wing modal analyses in Rust (benchmark).
#[pyfunction]
fn _modes_loop(py: Python<'_>, n: usize) -> PyResult<f64> {
    py.detach(|| {
        // What `Model.modes()` runs per call: the structure prepared and the modes solved.
        let model = flexwing::model::Model::paper_wing();
        let start = std::time::Instant::now();
        for _ in 0..n {
            std::hint::black_box(flexwing::analysis::structural::modes(
                &model,
                &ModesOptions::default(),
            )?);
        }
        Ok(start.elapsed().as_secs_f64())
    })
    .map_err(py_err)
}

#[pymodule]
fn _flexwing(m: &Bound<'_, PyModule>) -> PyResult<()> {
    interrupt::load_numpy(m.py())?;
    m.add_class::<Model>()?;
    m.add_class::<ModesResult>()?;
    m.add_class::<FrfResult>()?;
    m.add_class::<StateSpace>()?;
    m.add_class::<Branch>()?;
    m.add_class::<FlutterResult>()?;
    m.add_class::<TimeHistory>()?;
    m.add_class::<FlutterBoundary>()?;
    m.add_class::<Matrices>()?;
    m.add_class::<AeroTables>()?;
    m.add_class::<SweepPlan>()?;
    m.add("AnalysisError", m.py().get_type::<AnalysisError>())?;
    m.add_function(wrap_pyfunction!(_parse_axis, m)?)?;
    m.add_function(wrap_pyfunction!(_read_case, m)?)?;
    m.add_function(wrap_pyfunction!(_paper_wing_text, m)?)?;
    m.add_function(wrap_pyfunction!(_modes_loop, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
