//! The `motus` Python package: a thin shell over the Motus crates. Models and dynamics in
//! the style Pinocchio and MuJoCo users know (`model = motus.load_model(...)`, `data =
//! model.create_data()`, `motus.rnea(model, data, q, v, a)`), muscles, OpenSim's tools,
//! pipelines, experiments and orders, with float64 numpy arrays and named columns.

use motus_core::{Cancel, Data, DynamicsDerivatives, Silent};
use motus_muscle::{MomentArms, Musculoskeletal};
use nalgebra::DMatrix;
use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray1, ToPyArray};
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use std::sync::Arc;

fn runtime(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A model with its muscles: `builtin:NAME`, or a `.osim`, `.toml` or `.urdf` file.
#[pyclass(name = "Model", module = "motus", frozen)]
struct PyModel {
    spec: String,
    system: Arc<Musculoskeletal>,
}

/// The workspace of a model's algorithms (one per thread).
#[pyclass(name = "Data", module = "motus")]
struct PyData {
    spec: String,
    data: Data<f64>,
    derivatives: Option<Box<DynamicsDerivatives>>,
    arms: Option<Box<MomentArms>>,
}

fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows()).map(|r| m.row(r).iter().copied().collect()).collect();
    PyArray2::from_vec2(py, &rows).unwrap_or_else(|_| PyArray2::zeros(py, [m.nrows(), m.ncols()], false))
}

/// A 1-D float64 array of `n` entries, or a ValueError naming it.
fn vector(x: &PyReadonlyArray1<f64>, n: usize, what: &str, model: &PyModel) -> PyResult<Vec<f64>> {
    let v = x.as_slice().map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?.to_vec();
    if v.len() != n {
        return Err(PyValueError::new_err(format!("{what} has {} entries; model '{}' needs {n}", v.len(), model.system.model.name)));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what} holds a NaN or an infinite value")));
    }
    Ok(v)
}

fn check_data(model: &PyModel, data: &PyData) -> PyResult<()> {
    if data.spec != model.spec {
        return Err(PyValueError::new_err(format!("this Data was made for '{}', not '{}'", data.spec, model.spec)));
    }
    Ok(())
}

#[pymethods]
impl PyModel {
    /// Model name.
    #[getter]
    fn name(&self) -> String {
        self.system.model.name.clone()
    }
    /// Configuration size.
    #[getter]
    fn nq(&self) -> usize {
        self.system.model.nq
    }
    /// Velocity size.
    #[getter]
    fn nv(&self) -> usize {
        self.system.model.nv
    }
    /// Names of the configuration entries.
    #[getter]
    fn q_names(&self) -> Vec<String> {
        self.system.model.q_names.clone()
    }
    /// Names of the velocity entries (the order of matrices and torques).
    #[getter]
    fn v_names(&self) -> Vec<String> {
        self.system.model.v_names.clone()
    }
    /// Body names.
    #[getter]
    fn bodies(&self) -> Vec<String> {
        self.system.model.bodies.iter().map(|b| b.name.clone()).collect()
    }
    /// Muscle names.
    #[getter]
    fn muscles(&self) -> Vec<String> {
        self.system.muscles.iter().map(|m| m.name.clone()).collect()
    }
    /// A new workspace for this model.
    fn create_data(&self) -> PyData {
        PyData { spec: self.spec.clone(), data: Data::new(&self.system.model), derivatives: None, arms: None }
    }
    /// The default configuration.
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.system.model.default_q().to_pyarray(py)
    }
    /// A coordinate by name: its q and v indices, kind, range and default (rad or m).
    fn coordinate<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.system.model;
        let c = m.coordinates().find(|c| c.name == name).ok_or_else(|| PyKeyError::new_err(format!("'{name}' is not a coordinate of '{}' (known: {})", m.name, m.v_names.join(", "))))?;
        let d = PyDict::new(py);
        d.set_item("name", name)?;
        d.set_item("q_index", m.q_index(name))?;
        d.set_item("v_index", m.v_index(name))?;
        d.set_item("kind", if c.kind == motus_core::CoordinateKind::Rotational { "rotational" } else { "translational" })?;
        d.set_item("range", (c.range[0], c.range[1]))?;
        d.set_item("default", c.default)?;
        Ok(d)
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((py.import("motus")?.getattr("load_model")?, (self.spec.clone(),)))
    }
    fn __repr__(&self) -> String {
        format!("motus.Model('{}': nq = {}, nv = {}, {} bodies, {} muscles)", self.spec, self.nq(), self.nv(), self.system.model.nbodies(), self.system.muscles.len())
    }
}

#[pymethods]
impl PyData {
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((py.import("motus")?.getattr("_data_for")?, (self.spec.clone(),)))
    }
    fn __repr__(&self) -> String {
        format!("motus.Data('{}')", self.spec)
    }
}

/// Loads a model: `builtin:arm2`, or a `.osim`, `.toml` or `.urdf` file.
#[pyfunction]
fn load_model(py: Python<'_>, spec: &str) -> PyResult<PyModel> {
    let owned = spec.to_string();
    let loaded = py.allow_threads(move || motus_io::load_system(&owned)).map_err(|e| PyValueError::new_err(format!("{spec}: {e}")))?;
    Ok(PyModel { spec: spec.to_string(), system: Arc::new(loaded.system) })
}

#[pyfunction]
fn _data_for(py: Python<'_>, spec: &str) -> PyResult<PyData> {
    Ok(load_model(py, spec)?.create_data())
}

/// Inverse dynamics (recursive Newton-Euler): τ = M(q) a + C(q, v) v + g(q), len nv.
#[pyfunction]
fn rnea<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>, v: PyReadonlyArray1<f64>, a: PyReadonlyArray1<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check_data(model, data)?;
    let m = &model.system.model;
    let (q, v, a) = (vector(&q, m.nq, "q", model)?, vector(&v, m.nv, "v", model)?, vector(&a, m.nv, "a", model)?);
    Ok(motus_core::rnea(m, &mut data.data, &q, &v, &a, None).as_slice().to_pyarray(py))
}

/// The joint-space mass matrix M(q) (composite rigid bodies), nv × nv.
#[pyfunction]
fn crba<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    check_data(model, data)?;
    let m = &model.system.model;
    let q = vector(&q, m.nq, "q", model)?;
    Ok(matrix(py, motus_core::crba(m, &mut data.data, &q)))
}

/// Forward dynamics (articulated bodies): a = M(q)⁻¹ (τ − C(q, v) v − g(q)), len nv.
#[pyfunction]
fn aba<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>, v: PyReadonlyArray1<f64>, tau: PyReadonlyArray1<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check_data(model, data)?;
    let m = &model.system.model;
    let (q, v, tau) = (vector(&q, m.nq, "q", model)?, vector(&v, m.nv, "v", model)?, vector(&tau, m.nv, "tau", model)?);
    let a = motus_core::aba(m, &mut data.data, &q, &v, &tau, None).map_err(runtime)?;
    Ok(a.as_slice().to_pyarray(py))
}

/// C(q, v) v + g(q), len nv.
#[pyfunction]
fn nonlinear_effects<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>, v: PyReadonlyArray1<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check_data(model, data)?;
    let m = &model.system.model;
    let (q, v) = (vector(&q, m.nq, "q", model)?, vector(&v, m.nv, "v", model)?);
    Ok(motus_core::nonlinear_effects(m, &mut data.data, &q, &v).as_slice().to_pyarray(py))
}

/// Body poses at q: positions (nbodies, 3) in m and rotations (nbodies, 3, 3), world from body.
#[pyfunction]
fn forward_kinematics<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray3<f64>>)> {
    check_data(model, data)?;
    let m = &model.system.model;
    let q = vector(&q, m.nq, "q", model)?;
    motus_core::forward_kinematics_position(m, &mut data.data, &q);
    let poses = &data.data.world_from_body[..m.nbodies()];
    let positions: Vec<Vec<f64>> = poses.iter().map(|p| vec![p.translation.x, p.translation.y, p.translation.z]).collect();
    let rotations: Vec<Vec<Vec<f64>>> = poses.iter().map(|p| (0..3).map(|r| (0..3).map(|c| p.rotation[(r, c)]).collect()).collect()).collect();
    Ok((PyArray2::from_vec2(py, &positions).map_err(runtime)?, PyArray3::from_vec3(py, &rotations).map_err(runtime)?))
}

/// ∂τ/∂q and ∂τ/∂v of the inverse dynamics, nv × nv each.
#[pyfunction]
fn rnea_derivatives<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>, v: PyReadonlyArray1<f64>, a: PyReadonlyArray1<f64>) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
    check_data(model, data)?;
    let m = &model.system.model;
    let (q, v, a) = (vector(&q, m.nq, "q", model)?, vector(&v, m.nv, "v", model)?, vector(&a, m.nv, "a", model)?);
    let d = data.derivatives.get_or_insert_with(|| Box::new(DynamicsDerivatives::new(m)));
    d.rnea_derivatives(m, &q, &v, &a);
    Ok((matrix(py, &d.dtau_dq), matrix(py, &d.dtau_dv)))
}

/// ∂a/∂q, ∂a/∂v and ∂a/∂τ of the forward dynamics, nv × nv each.
#[pyfunction]
fn aba_derivatives<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>, v: PyReadonlyArray1<f64>, tau: PyReadonlyArray1<f64>) -> PyResult<Bound<'py, PyTuple>> {
    check_data(model, data)?;
    let m = &model.system.model;
    let (q, v, tau) = (vector(&q, m.nq, "q", model)?, vector(&v, m.nv, "v", model)?, vector(&tau, m.nv, "tau", model)?);
    let d = data.derivatives.get_or_insert_with(|| Box::new(DynamicsDerivatives::new(m)));
    d.aba_derivatives(m, &q, &v, &tau).map_err(runtime)?;
    PyTuple::new(py, [matrix(py, &d.dddq_dq), matrix(py, &d.dddq_dv), matrix(py, &d.dddq_dtau)])
}

/// Muscle-tendon lengths at q (m), one per muscle.
#[pyfunction]
fn muscle_lengths<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check_data(model, data)?;
    let q = vector(&q, model.system.model.nq, "q", model)?;
    let arms = data.arms.get_or_insert_with(|| Box::new(MomentArms::new(&model.system)));
    let mut out = vec![0.0; model.system.muscles.len()];
    arms.lengths(&model.system, &q, &mut out).map_err(runtime)?;
    Ok(out.to_pyarray(py))
}

/// Moment arms r = −∂l/∂q at q (m), muscles × nv.
#[pyfunction]
fn moment_arms<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    check_data(model, data)?;
    let q = vector(&q, model.system.model.nq, "q", model)?;
    let arms = data.arms.get_or_insert_with(|| Box::new(MomentArms::new(&model.system)));
    let mut out = DMatrix::zeros(model.system.muscles.len(), model.system.model.nv);
    arms.moment_arms(&model.system, &q, &mut out).map_err(runtime)?;
    Ok(matrix(py, &out))
}

/// Muscle lengthening speeds at (q, v) (m/s), one per muscle.
#[pyfunction]
fn muscle_speeds<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>, v: PyReadonlyArray1<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check_data(model, data)?;
    let (q, v) = (vector(&q, model.system.model.nq, "q", model)?, vector(&v, model.system.model.nv, "v", model)?);
    let arms = data.arms.get_or_insert_with(|| Box::new(MomentArms::new(&model.system)));
    let mut out = vec![0.0; model.system.muscles.len()];
    arms.speeds(&model.system, &q, &v, &mut out).map_err(runtime)?;
    Ok(out.to_pyarray(py))
}

/// Tendon forces at (q, v) and the muscles' activations (N), one per muscle: rigid tendons
/// at the lengthening speed, elastic tendons at static equilibrium.
#[pyfunction]
fn muscle_forces<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<f64>, v: PyReadonlyArray1<f64>, activations: PyReadonlyArray1<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check_data(model, data)?;
    let n = model.system.muscles.len();
    let (q, v, a) = (vector(&q, model.system.model.nq, "q", model)?, vector(&v, model.system.model.nv, "v", model)?, vector(&activations, n, "activations", model)?);
    let arms = data.arms.get_or_insert_with(|| Box::new(MomentArms::new(&model.system)));
    let (mut lengths, mut speeds) = (vec![0.0; n], vec![0.0; n]);
    arms.lengths(&model.system, &q, &mut lengths).map_err(runtime)?;
    arms.speeds(&model.system, &q, &v, &mut speeds).map_err(runtime)?;
    let forces: Vec<f64> = model.system.muscles.iter().enumerate().map(|(i, m)| m.fiber_state(a[i], lengths[i], speeds[i]).map(|f| f.tendon_force)).collect::<Result<_, _>>().map_err(runtime)?;
    Ok(forces.to_pyarray(py))
}

/// Progress reported to a Python callable `progress(stage, done, total)`, about every
/// percent, from the thread that runs the work.
struct PyProgress {
    callback: Option<Py<PyAny>>,
    stage: String,
    total: u64,
    last: u64,
}

impl motus_core::Progress for PyProgress {
    fn stage(&mut self, name: &str, total: u64, _unit: &str) {
        self.stage = name.to_string();
        self.total = total;
        self.last = 0;
    }
    fn advance(&mut self, done: u64) {
        let Some(cb) = &self.callback else { return };
        if done == self.total || done >= self.last + (self.total / 100).max(1) {
            self.last = done;
            Python::with_gil(|py| {
                let _ = cb.call1(py, (self.stage.as_str(), done, self.total));
            });
        }
    }
}

fn progress_of(callback: Option<Bound<'_, PyAny>>) -> PyProgress {
    PyProgress { callback: callback.map(|c| c.unbind()), stage: String::new(), total: 0, last: 0 }
}

/// A table of results: `time` (s), `columns` (names with units), `data` (rows × columns).
#[pyclass(name = "Table", module = "motus", frozen)]
struct PyTable {
    #[pyo3(get)]
    name: String,
    #[pyo3(get)]
    columns: Vec<String>,
    time: Vec<f64>,
    values: Vec<f64>,
}

#[pymethods]
impl PyTable {
    /// Times (s).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.time.to_pyarray(py)
    }
    /// Values, rows × columns.
    #[getter]
    fn data<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.columns.len();
        let rows: Vec<Vec<f64>> = self.values.chunks(n.max(1)).map(|r| r.to_vec()).collect();
        if rows.is_empty() {
            return Ok(PyArray2::zeros(py, [0, n], false));
        }
        PyArray2::from_vec2(py, &rows).map_err(runtime)
    }
    /// One column by name.
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let c = self.columns.iter().position(|x| x == name).ok_or_else(|| PyKeyError::new_err(format!("no column '{name}' in '{}' (columns: {})", self.name, self.columns.join(", "))))?;
        let n = self.columns.len();
        Ok(self.values.iter().skip(c).step_by(n).copied().collect::<Vec<_>>().to_pyarray(py))
    }
    /// A pandas DataFrame indexed by time (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("columns", PyList::new(py, &self.columns)?)?;
        kwargs.set_item("index", self.time(py))?;
        pandas.getattr("DataFrame")?.call((self.data(py)?,), Some(&kwargs))
    }
    fn __len__(&self) -> usize {
        self.time.len()
    }
    fn __repr__(&self) -> String {
        format!("motus.Table('{}': {} rows × {} columns)", self.name, self.time.len(), self.columns.len())
    }
}

/// A state database as one table of every channel.
fn database_table(name: &str, db: &motus_sim::StateDatabase) -> PyTable {
    let mut values = Vec::with_capacity(db.len() * db.channels.len());
    for k in 0..db.len() {
        values.extend(db.channels.iter().map(|c| c.values[k]));
    }
    PyTable { name: name.into(), columns: db.channels.iter().map(|c| c.name.clone()).collect(), time: db.time.clone(), values }
}

fn table(name: &str, t: &motus_io::table::Table) -> PyTable {
    PyTable { name: name.to_string(), columns: t.labels.clone(), time: t.time.clone(), values: t.data.clone() }
}

fn tables_of<'py>(py: Python<'py>, files: &[(String, motus_io::results::ResultFile)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, f) in files {
        if let motus_io::results::ResultFile::Table(t) = f {
            d.set_item(name, table(name, t))?;
        }
    }
    Ok(d)
}

/// Runs a virtual experiment file and writes its results; returns the state database as a
/// Table (every channel, units in `units`), the summary and the result tables.
/// `progress(stage, done, total)` hears how far it is.
#[pyfunction]
#[pyo3(signature = (experiment, progress=None))]
fn run<'py>(py: Python<'py>, experiment: &str, progress: Option<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let path = std::path::PathBuf::from(experiment);
    let mut sink = progress_of(progress);
    let outcome = py
        .allow_threads(|| -> anyhow::Result<motus_sim::Outcome> {
            let e = motus_sim::Experiment::from_file(&path)?;
            let outcome = e.run(&mut sink, &Cancel::new())?;
            outcome.write()?;
            Ok(outcome)
        })
        .map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
    let db = &outcome.database;
    let d = PyDict::new(py);
    d.set_item("database", database_table("state database", db))?;
    d.set_item("units", db.channels.iter().map(|c| (c.name.clone(), c.unit.clone())).collect::<std::collections::BTreeMap<_, _>>())?;
    d.set_item("summary", outcome.summary.join("\n"))?;
    d.set_item("stopped", outcome.stopped.map(|e| e.to_string()))?;
    d.set_item("tables", tables_of(py, &outcome.files)?)?;
    d.set_item("output", outcome.output.display().to_string())?;
    Ok(d)
}

/// Runs a pipeline file (IK → ID → SO → JR → EMG) and writes its results; returns its tables
/// by file name, the summary and the stage times. `progress(stage, done, total)` hears how
/// far it is.
#[pyfunction]
#[pyo3(signature = (pipeline, progress=None))]
fn analyze<'py>(py: Python<'py>, pipeline: &str, progress: Option<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let path = std::path::PathBuf::from(pipeline);
    let mut sink = progress_of(progress);
    let outcome = py
        .allow_threads(|| -> anyhow::Result<motus_analysis::pipeline::PipelineOutcome> {
            let p = motus_analysis::pipeline::Pipeline::from_file(&path)?;
            let outcome = p.run(&mut sink, &Cancel::new())?;
            outcome.write()?;
            Ok(outcome)
        })
        .map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
    let d = PyDict::new(py);
    d.set_item("tables", tables_of(py, &outcome.files)?)?;
    d.set_item("summary", outcome.summary.join("\n"))?;
    d.set_item("stage_times", outcome.stage_times)?;
    Ok(d)
}

/// Solves an optimal control problem file (`motus ocp`); writes its result files into
/// `output` when given. Returns the status in words, whether it is optimal, the objective,
/// iterations, solve time (s), largest constraint violation, the summary and the tables by
/// file name. `progress(stage, done, total)` hears IPOPT's iterations.
#[pyfunction]
#[pyo3(signature = (problem, output=None, progress=None))]
fn ocp<'py>(py: Python<'py>, problem: &str, output: Option<&str>, progress: Option<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let path = std::path::PathBuf::from(problem);
    let out = output.map(std::path::PathBuf::from);
    let mut sink = progress_of(progress);
    let (solution, files) = py
        .allow_threads(|| -> anyhow::Result<_> {
            let file = motus_ocp::read(&path)?;
            let solution = motus_ocp::solve_refined(&file, &mut sink, &Cancel::new(), &mut |_| {})?;
            let files = solution.files();
            if let Some(dir) = &out {
                motus_io::results::write_results(dir, &files)?;
            }
            Ok((solution, files))
        })
        .map_err(|e| PyValueError::new_err(format!("{problem}: {e:#}")))?;
    let d = PyDict::new(py);
    d.set_item("status", solution.status.describe())?;
    d.set_item("optimal", solution.status.is_optimal())?;
    d.set_item("objective", solution.objective)?;
    d.set_item("iterations", solution.iterations)?;
    d.set_item("seconds", solution.seconds)?;
    d.set_item("violation", solution.violation)?;
    d.set_item("summary", solution.summary())?;
    d.set_item("tables", tables_of(py, &files)?)?;
    Ok(d)
}

/// An OpenSim tool's outcome: its tables by file name, and what it reports.
fn tool_result<'py>(py: Python<'py>, outcome: anyhow::Result<motus_analysis::tools::ToolOutcome>) -> PyResult<Bound<'py, PyDict>> {
    let outcome = outcome.map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
    let d = PyDict::new(py);
    let t = PyDict::new(py);
    for (path, f) in &outcome.files {
        if let motus_io::results::ResultFile::Table(table_) = f {
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            t.set_item(&name, table(&name, table_))?;
        }
    }
    d.set_item("tables", t)?;
    d.set_item("report", outcome.lines.join("\n"))?;
    Ok(d)
}

/// OpenSim's inverse kinematics from its setup file (nothing written).
#[pyfunction]
fn ik<'py>(py: Python<'py>, setup: &str) -> PyResult<Bound<'py, PyDict>> {
    let path = std::path::PathBuf::from(setup);
    let outcome = py.allow_threads(move || motus_analysis::tools::inverse_kinematics_tool(&path, &Default::default(), &mut Silent, &Cancel::new()));
    tool_result(py, outcome)
}

/// OpenSim's inverse dynamics from its setup file (nothing written).
#[pyfunction]
fn id<'py>(py: Python<'py>, setup: &str) -> PyResult<Bound<'py, PyDict>> {
    let path = std::path::PathBuf::from(setup);
    let outcome = py.allow_threads(move || motus_analysis::tools::inverse_dynamics_tool(&path, &Default::default(), &mut Silent, &Cancel::new()));
    tool_result(py, outcome)
}

/// OpenSim's static optimization from an AnalyzeTool setup file (nothing written).
#[pyfunction]
fn so<'py>(py: Python<'py>, setup: &str) -> PyResult<Bound<'py, PyDict>> {
    let path = std::path::PathBuf::from(setup);
    let outcome = py.allow_threads(move || motus_analysis::tools::static_optimization_tool(&path, &Default::default(), false, &mut Silent, &Cancel::new()));
    tool_result(py, outcome)
}

/// OpenSim's computed muscle control from a CMCTool setup file (nothing written); with
/// `opensim_pennation`, Millard muscles are weighed as OpenSim 4.6 weighs them.
#[pyfunction]
#[pyo3(signature = (setup, opensim_pennation=false))]
fn cmc<'py>(py: Python<'py>, setup: &str, opensim_pennation: bool) -> PyResult<Bound<'py, PyDict>> {
    let path = std::path::PathBuf::from(setup);
    let overrides = motus_analysis::tools::CmcOverrides { opensim_pennation, ..Default::default() };
    let outcome = py.allow_threads(move || motus_analysis::tools::cmc_tool(&path, &overrides, &mut Silent, &Cancel::new()));
    tool_result(py, outcome)
}

/// OpenSim's joint reactions from an AnalyzeTool setup file (nothing written).
#[pyfunction]
#[pyo3(signature = (setup, forces=None))]
fn jr<'py>(py: Python<'py>, setup: &str, forces: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
    let path = std::path::PathBuf::from(setup);
    let forces = forces.map(std::path::PathBuf::from);
    let outcome = py.allow_threads(move || motus_analysis::tools::joint_reaction_tool(&path, &Default::default(), forces.as_deref(), &mut Silent, &Cancel::new()));
    tool_result(py, outcome)
}

/// Orders in natural language on a model (Multon et al. 1997 §4).
#[pyclass(name = "Session", module = "motus")]
struct PySession {
    session: motus_sim::Session,
}

#[pymethods]
impl PySession {
    #[new]
    fn new(py: Python<'_>, model: &str) -> PyResult<Self> {
        let spec = model.to_string();
        let session = py.allow_threads(move || motus_sim::Session::new(&spec, None)).map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
        Ok(Self { session })
    }
    /// Understands, plans and runs an order; returns the plan, the answers and the outcome.
    fn say<'py>(&mut self, py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
        let session = &mut self.session;
        let reply = py.allow_threads(|| session.say(text, &mut Silent, &Cancel::new())).map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
        let d = PyDict::new(py);
        d.set_item("answers", reply.answers.clone())?;
        d.set_item("plan", reply.steps.iter().map(|s| s.plan.clone()).collect::<Vec<_>>())?;
        d.set_item("outcome", reply.steps.iter().map(|s| s.outcome.clone()).collect::<Vec<_>>())?;
        d.set_item("stopped", reply.stopped.clone())?;
        d.set_item("text", reply.text())?;
        Ok(d)
    }
    /// The motion so far: every channel of the state database, by name (deg, m, N·m...).
    fn database(&self) -> PyTable {
        database_table("session", &self.session.database())
    }
    /// The current configuration (rad or m).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.session.q.to_pyarray(py)
    }
    /// Undoes the last order that moved.
    fn undo(&mut self) -> PyResult<String> {
        self.session.undo().map_err(|e| PyValueError::new_err(e.to_string()))
    }
    /// Back to the start.
    fn reset(&mut self) {
        self.session.reset();
    }
}

fn record_dict<'py>(py: Python<'py>, r: &motus_sim::sweep::RunRecord, sweep: &motus_sim::sweep::Sweep) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("run", r.run)?;
    d.set_item("status", &r.status)?;
    d.set_item("error", &r.error)?;
    let p = PyDict::new(py);
    for (name, v) in sweep.parameter_names().iter().zip(&r.parameters) {
        p.set_item(name, v)?;
    }
    d.set_item("parameters", p)?;
    let m = PyDict::new(py);
    for (name, v) in sweep.metric_names().iter().zip(&r.metrics) {
        m.set_item(name, v)?;
    }
    d.set_item("metrics", m)?;
    Ok(d)
}

fn sweep_result<'py>(py: Python<'py>, sweep: &motus_sim::sweep::Sweep, outcome: &motus_sim::sweep::SweepOutcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let runs = PyList::empty(py);
    for r in &outcome.runs {
        runs.append(record_dict(py, r, sweep)?)?;
    }
    d.set_item("runs", runs)?;
    d.set_item("csv", outcome.output.join("runs.csv").display().to_string())?;
    d.set_item("sqlite", outcome.output.join("sweep.sqlite").display().to_string())?;
    Ok(d)
}

fn open_sweep(path: &str) -> PyResult<motus_sim::sweep::Sweep> {
    motus_sim::sweep::Sweep::from_file(std::path::Path::new(path)).map_err(|e| PyValueError::new_err(format!("{e:#}")))
}

/// Runs a sweep file on this machine (`threads` 0: every core), resuming what is done.
#[pyfunction]
#[pyo3(signature = (sweep, threads=0))]
fn sweep_local<'py>(py: Python<'py>, sweep: &str, threads: usize) -> PyResult<Bound<'py, PyDict>> {
    let s = open_sweep(sweep)?;
    let outcome = py.allow_threads(|| s.run(threads, &mut Silent, &Cancel::new())).map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
    sweep_result(py, &s, &outcome)
}

/// The number of runs of a sweep file's design.
#[pyfunction]
fn sweep_size(sweep: &str) -> PyResult<usize> {
    open_sweep(sweep)?.design().map(|d| d.len()).map_err(|e| PyValueError::new_err(format!("{e:#}")))
}

/// Runs run `k` of a sweep alone (one task of a cluster) and leaves its record.
#[pyfunction]
fn sweep_task<'py>(py: Python<'py>, sweep: &str, k: usize) -> PyResult<Bound<'py, PyDict>> {
    let s = open_sweep(sweep)?;
    let r = py.allow_threads(|| s.run_task(k)).map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
    record_dict(py, &r, &s)
}

/// Gathers the records of a sweep's tasks into runs.csv and sweep.sqlite.
#[pyfunction]
fn sweep_collect<'py>(py: Python<'py>, sweep: &str) -> PyResult<Bound<'py, PyDict>> {
    let s = open_sweep(sweep)?;
    let (outcome, missing) = s.collect().map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
    let d = sweep_result(py, &s, &outcome)?;
    d.set_item("missing", missing)?;
    Ok(d)
}

/// Motus: virtual experiments on human motion.
#[pymodule]
fn motus(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_class::<PyData>()?;
    m.add_class::<PyTable>()?;
    m.add_class::<PySession>()?;
    for f in [
        wrap_pyfunction!(load_model, m)?,
        wrap_pyfunction!(_data_for, m)?,
        wrap_pyfunction!(rnea, m)?,
        wrap_pyfunction!(crba, m)?,
        wrap_pyfunction!(aba, m)?,
        wrap_pyfunction!(nonlinear_effects, m)?,
        wrap_pyfunction!(forward_kinematics, m)?,
        wrap_pyfunction!(rnea_derivatives, m)?,
        wrap_pyfunction!(aba_derivatives, m)?,
        wrap_pyfunction!(muscle_lengths, m)?,
        wrap_pyfunction!(moment_arms, m)?,
        wrap_pyfunction!(muscle_speeds, m)?,
        wrap_pyfunction!(muscle_forces, m)?,
        wrap_pyfunction!(run, m)?,
        wrap_pyfunction!(analyze, m)?,
        wrap_pyfunction!(ocp, m)?,
        wrap_pyfunction!(ik, m)?,
        wrap_pyfunction!(id, m)?,
        wrap_pyfunction!(so, m)?,
        wrap_pyfunction!(cmc, m)?,
        wrap_pyfunction!(jr, m)?,
        wrap_pyfunction!(sweep_local, m)?,
        wrap_pyfunction!(sweep_size, m)?,
        wrap_pyfunction!(sweep_task, m)?,
        wrap_pyfunction!(sweep_collect, m)?,
    ] {
        m.add_function(f)?;
    }
    let py = m.py();
    let code = std::ffi::CString::new(include_str!("sweep.py")).map_err(runtime)?;
    let sweep = PyModule::from_code(py, &code, c"motus/sweep.py", c"motus.sweep")?;
    m.setattr("sweep", &sweep)?;
    m.index()?.append("sweep")?;
    py.import("sys")?.getattr("modules")?.set_item("motus.sweep", sweep)?;
    Ok(())
}
