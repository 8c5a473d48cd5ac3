//! `visuomotor_som`: the visuomotor controller from Python, NumPy in and out.
//!
//! A front end like `vmc`, over the `runs` crate: configs are loaded and validated by
//! `runs::config`, training is `runs::job::train` (the same seed gives the same map and
//! learning curve as `vmc train`, to the bit), map files are `vmc`'s `map.json` (origin and
//! verdict included), reaches are `runs::maps`'. This crate only converts: Python
//! objects and NumPy arrays in, typed errors to Python exceptions, NumPy arrays out. Training
//! and reaching run with the GIL released.

mod own;

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use runs::config::{Config, ConfigError, MAX_TRIALS};
use runs::job::{self, Keep};
use runs::maps as reach;
use runs::reaching::{self, DEFAULT_CORRECTIONS, ReachOptions};
use runs::test_protocol::Plan;

/// The paper's setup, `configs/redundant-5dof.toml`, as shipped.
const PAPER_TOML: &str = include_str!("../../../configs/redundant-5dof.toml");
/// The name `Setup.paper()` gives in errors (the file it was embedded from).
const PAPER_PATH: &str = "configs/redundant-5dof.toml";
/// This module's name in a map's origin (`vmc` writes `vmc VERSION (COMMIT)`).
const TRAINER: &str = concat!("visuomotor_som ", env!("CARGO_PKG_VERSION"), " (Python)");
/// `train` calls `progress` and checks for Ctrl-C every this many trials (and after the last).
const CHECK_EVERY: u64 = 1000;

/// A config's error as `vmc check` prints it (the chain of causes, `anyhow`'s `{:#}`), raised
/// as `ValueError`; a file that cannot be read raises `FileNotFoundError` or `OSError`.
fn config_error(e: ConfigError) -> PyErr {
    let not_found = matches!(&e, ConfigError::Read { source, .. }
        if source.kind() == std::io::ErrorKind::NotFound);
    let unreadable = matches!(&e, ConfigError::Read { .. });
    let message = format!("{:#}", anyhow::Error::from(e));
    if not_found {
        PyFileNotFoundError::new_err(message)
    } else if unreadable {
        PyOSError::new_err(message)
    } else {
        PyValueError::new_err(message)
    }
}

/// A `runs` error: a file that cannot be read or written raises `OSError` (or
/// `FileNotFoundError`), a file or setup that cannot be used `ValueError`.
fn runs_error(e: runs::Error) -> PyErr {
    match e {
        runs::Error::Config(c) => config_error(c),
        runs::Error::Io { ref source, .. } => {
            let not_found = source.kind() == std::io::ErrorKind::NotFound;
            let message = format!("{:#}", anyhow::Error::from(e));
            if not_found {
                PyFileNotFoundError::new_err(message)
            } else {
                PyOSError::new_err(message)
            }
        }
        other => PyValueError::new_err(format!("{:#}", anyhow::Error::from(other))),
    }
}

/// A validated experimental setup: the arm, the cameras, the work space, the lattice and how
/// it learns (one TOML config, as `vmc` reads it).
///
/// Make one with `Setup.from_toml(path)`, `Setup.from_str(text)` or `Setup.paper()`. An invalid
/// config raises `ValueError` with the message `vmc check` prints (the file, the line and field
/// at fault, what is accepted). A Setup is immutable; its array properties return copies.
#[pyclass(name = "Setup", module = "visuomotor_som", frozen)]
struct PySetup {
    inner: runs::config::Setup,
}

impl PySetup {
    fn parse(text: &str, path: &Path) -> PyResult<Self> {
        Config::parse(text, path)
            .map(|inner| Self { inner })
            .map_err(config_error)
    }
}

#[pymethods]
impl PySetup {
    /// Setup.from_toml(path) -> Setup
    ///
    /// Reads and validates a config file (str or os.PathLike). Raises FileNotFoundError or
    /// OSError if it cannot be read, ValueError (the file, field and what is accepted, as
    /// `vmc check` prints it) if it is not a valid config.
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        Config::load(&path)
            .map(|inner| Self { inner })
            .map_err(config_error)
    }

    /// Setup.from_str(text, name="<string>") -> Setup
    ///
    /// Parses and validates a config from TOML text; `name` stands for the file in error
    /// messages, and a URDF file the config names is read relative to `name`'s directory (the
    /// current directory for "<string>"). Raises ValueError if it is not a valid config.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn from_str(text: &str, name: &str) -> PyResult<Self> {
        Self::parse(text, Path::new(name))
    }

    /// Setup.paper() -> Setup
    ///
    /// The paper's setup: `configs/redundant-5dof.toml` as shipped with this module (a 5-joint
    /// arm, two cameras, a 7 x 12 x 4 lattice, 10 000 trials).
    #[staticmethod]
    fn paper() -> PyResult<Self> {
        Self::parse(PAPER_TOML, Path::new(PAPER_PATH))
    }

    /// The config's name (str).
    #[getter]
    fn name(&self) -> String {
        self.inner.config.name.clone()
    }

    /// The config's number of learning trials (int): what `train` runs by default.
    #[getter]
    fn trials(&self) -> u64 {
        self.inner.config.trials
    }

    /// The arm's number of joints (int).
    #[getter]
    fn joint_count(&self) -> usize {
        self.inner.arm.joint_count()
    }

    /// The lattice's side lengths (tuple of int), e.g. (7, 12, 4).
    #[getter]
    fn lattice_shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.inner.lattice.shape())
    }

    /// The number of neurons (int): the product of `lattice_shape`.
    #[getter]
    fn neuron_count(&self) -> usize {
        self.inner.lattice.len()
    }

    /// The box of training targets: a new (2, 3) float64 array, row 0 the corner with the
    /// smallest coordinates, row 1 the largest (metres).
    #[getter]
    fn work_space<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let ws = &self.inner.config.work_space;
        let rows = [ws.min, ws.max].concat();
        Array2::from_shape_vec((2, 3), rows)
            .expect("2 x 3 numbers")
            .into_pyarray(py)
    }

    /// The work space's longest edge D (float, metres): errors are given as fractions of it.
    #[getter]
    fn linear_dimension(&self) -> f64 {
        self.inner.config.work_space.linear_dimension()
    }

    /// to_toml() -> str
    ///
    /// The whole config as TOML (resolved: every default written out), as a map file's origin
    /// keeps it. `Setup.from_str(s.to_toml())` gives the same setup.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.inner.config)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot write the setup as TOML: {e}")))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PySetup>()
            .is_ok_and(|o| o.get().inner.config == self.inner.config)
    }

    fn __repr__(&self) -> String {
        format!(
            "Setup(name={:?}, joints={}, lattice={:?}, trials={})",
            self.inner.config.name,
            self.inner.arm.joint_count(),
            self.inner.lattice.shape(),
            self.inner.config.trials
        )
    }
}

/// A trained map: the network, the setup it reaches in, where it comes from and its verdict.
///
/// Made by `train(...)` or `Map.load(path)`; `save(path)` writes the same `map.json` as
/// `vmc train` (which `vmc reach --map` reads). A Map is immutable: every array property
/// returns a new float64 array (a copy).
#[pyclass(name = "Map", module = "visuomotor_som", frozen)]
struct PyMap {
    map: reach::Map,
    /// Per trial (error, gross error) as fractions of D, for a map trained in this process.
    curve: Option<(Vec<f64>, Vec<f64>)>,
    /// The test protocol's checkpoints, for a map trained in this process.
    test: Option<runs::test_protocol::TestCurve>,
}

impl PyMap {
    fn file(&self) -> visuomotor::MapFile {
        let mut file = self.map.network.to_map_file();
        file.origin.clone_from(&self.map.origin);
        file.verdict.clone_from(&self.map.verdict);
        file
    }

    fn per_neuron<'py>(
        &self,
        py: Python<'py>,
        row: impl Fn(usize) -> Vec<f64>,
    ) -> Bound<'py, PyArray2<f64>> {
        let n = self.map.network.node_count();
        let flat: Vec<f64> = (0..n).flat_map(row).collect();
        let width = flat.len() / n.max(1);
        Array2::from_shape_vec((n, width), flat)
            .expect("equal rows")
            .into_pyarray(py)
    }
}

#[pymethods]
impl PyMap {
    /// Map.load(path) -> Map
    ///
    /// Loads a `map.json` written by `vmc train` or `Map.save`, with the setup it carries.
    /// Raises FileNotFoundError/OSError if it cannot be read, ValueError if it is not a map
    /// file this version reads (truncated, a non-finite number, no setup, ...).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let map = py.detach(|| reach::load(&path, None)).map_err(runs_error)?;
        Ok(Self {
            map,
            curve: None,
            test: None,
        })
    }

    /// save(path) -> None
    ///
    /// Writes the map as `vmc train` writes `map.json` (the network, its origin: the setup as
    /// TOML, seed, trials, trainer; its verdict), atomically: a temporary file beside it,
    /// renamed over it.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        runs::files::write_bytes(&path, self.file().to_json().as_bytes()).map_err(runs_error)
    }

    /// to_json() -> str
    ///
    /// The map file's text, exactly what `save` writes.
    fn to_json(&self) -> String {
        self.file().to_json()
    }

    /// reach(targets) -> Reaches
    ///
    /// Reaches each target with the map, learning off: the gross move to the winner's posture,
    /// then the fine move (eq. 1), as `vmc reach` does.
    ///
    /// reach(targets, corrections=3, until_mm=None) -> Reaches
    ///
    /// Reaches every target with learning off: the gross move, then up to `corrections` visual
    /// corrections with the winner's Jacobian, each undone when it does not bring what the
    /// cameras see closer (1 is the paper's reach; 0 the gross move alone), stopping early once
    /// the cameras see the end effector within `until_mm` millimetres' worth of the target.
    ///
    /// targets: anything `np.asarray(targets, dtype=np.float64)` accepts, of shape (N, 3)
    /// (metres) or (3,) for one target (treated as (1, 3)): lists, tuples, float32 or int
    /// arrays. What cannot be converted raises TypeError; other shapes and non-finite
    /// coordinates raise ValueError. A target the cameras cannot see is not an error: its row
    /// has status "target_unseen", winner -1 and NaN, and its warnings say why.
    #[pyo3(signature = (targets, corrections = DEFAULT_CORRECTIONS, until_mm = None))]
    fn reach(
        &self,
        py: Python<'_>,
        targets: &Bound<'_, PyAny>,
        corrections: usize,
        until_mm: Option<f64>,
    ) -> PyResult<PyReaches> {
        let points = targets_of(targets)?;
        let options = ReachOptions {
            corrections,
            until_m: until_mm.map(|mm| mm / 1000.0),
        };
        options
            .validate()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let map = &self.map;
        let rows = py
            .detach(|| reaching::reach_all(map, &points, &options))
            .map_err(runs_error)?;
        Ok(PyReaches::new(py, map, &points, rows, corrections))
    }

    /// The setup the map reaches in (a Setup: the one it was trained on, from its file).
    #[getter]
    fn setup(&self) -> PySetup {
        PySetup {
            inner: self.map.setup.clone(),
        }
    }

    /// The lattice's side lengths (tuple of int).
    #[getter]
    fn lattice_shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.map.network.topology().lattice().shape())
    }

    /// The number of neurons (int).
    #[getter]
    fn neuron_count(&self) -> usize {
        self.map.network.node_count()
    }

    /// The number of joints (int).
    #[getter]
    fn joint_count(&self) -> usize {
        self.map.network.joints()
    }

    /// The learning trials the network has run (int; its schedules' position).
    #[getter]
    fn trials(&self) -> u64 {
        self.map.network.stats().trials
    }

    /// w_s, each neuron's position in the cameras' 4-D input space (retina coordinates; a map
    /// that whitens its input has its w mapped back): a new (neurons, 4) float64 array (a copy),
    /// neurons in lattice order (row-major over `lattice_shape`).
    #[getter]
    fn w<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.per_neuron(py, |s| self.map.network.w_in_retina(s).to_vec())
    }

    /// theta_s, each neuron's gross-move posture (radians): a new (neurons, joints) float64
    /// array (a copy).
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.per_neuron(py, |s| self.map.network.theta(s).to_vec())
    }

    /// A_s, each neuron's learnt inverse Jacobian (radians per retina unit, eq. 1:
    /// dtheta = A_s (u - v_i)): a new (neurons, joints, 4) float64 array (a copy).
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let net = &self.map.network;
        let (n, j) = (net.node_count(), net.joints());
        let flat: Vec<f64> = (0..n).flat_map(|s| net.a(s).to_vec()).collect();
        Array3::from_shape_vec((n, j, 4), flat)
            .expect("4 n numbers per neuron")
            .into_pyarray(py)
    }

    /// The learning curve of a map trained in this process: a new (trials, 2) float64 array (a copy),
    /// column 0 the error after the fine move, column 1 after the gross move, both fractions of
    /// the work space's size D; NaN where the cameras did not see the target. None for a map
    /// from `Map.load` (map files do not keep it).
    #[getter]
    fn learning_curve<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        let (e, g) = self.curve.as_ref()?;
        let flat: Vec<f64> = e.iter().zip(g).flat_map(|(&a, &b)| [a, b]).collect();
        let curve = Array2::from_shape_vec((e.len(), 2), flat).expect("two numbers per trial");
        Some(curve.into_pyarray(py))
    }

    /// The test protocol of a map trained in this process (None for a map from `Map.load`, or
    /// trained with `test=False`): a dict of new float64 arrays, "trial" (C,) the checkpoints
    /// (trials learnt, 0 the initial map), and (C, K + 1) arrays "median_m", "p90_m", "worst_m"
    /// (metres) and "within_1mm" (a share), column k after k corrections (0: the gross move), on
    /// 500 held-out targets with learning off.
    #[getter]
    fn test_error<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(curve) = &self.test else {
            return Ok(None);
        };
        let c = curve.checkpoints.len();
        let k = curve.checkpoints.first().map_or(1, |c| c.by_k.len());
        let d = PyDict::new(py);
        let trials: Array1<i64> = curve
            .checkpoints
            .iter()
            .map(|c| i64::try_from(c.trial).expect("a trial count fits in i64"))
            .collect();
        d.set_item("trial", trials.into_pyarray(py))?;
        let column = |f: fn(&runs::test_protocol::Errors) -> f64| {
            let flat: Vec<f64> = curve
                .checkpoints
                .iter()
                .flat_map(|c| c.by_k.iter().map(f))
                .collect();
            Array2::from_shape_vec((c, k), flat).expect("K + 1 numbers per checkpoint")
        };
        d.set_item("median_m", column(|e| e.median_m).into_pyarray(py))?;
        d.set_item("p90_m", column(|e| e.p90_m).into_pyarray(py))?;
        d.set_item("worst_m", column(|e| e.worst_m).into_pyarray(py))?;
        d.set_item("within_1mm", column(|e| e.within_1mm).into_pyarray(py))?;
        Ok(Some(d))
    }

    /// The trainer's verdict: a dict {"converged": bool, "final_error": float (a fraction of
    /// D, as "measured_as" says: the median test error after one correction on held-out
    /// targets, learning off, for maps trained since the test protocol), "level": float (the
    /// level it was judged against, 0.01), "cause": str or None (what a diagnosis found when it
    /// did not converge), "measured_as": str or None}, or None if the map was not judged.
    #[getter]
    fn verdict<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(v) = &self.map.verdict else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("converged", v.converged)?;
        d.set_item("final_error", v.final_error)?;
        d.set_item("level", v.level)?;
        d.set_item("cause", v.cause.clone())?;
        d.set_item("measured_as", v.measured_as.clone())?;
        Ok(Some(d))
    }

    /// Where the map comes from: a dict {"seed": int, "trials": int, "trainer": str} (the
    /// setup is `Map.setup`), or None for a map whose trainer kept no origin.
    #[getter]
    fn origin<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(o) = &self.map.origin else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("seed", o.seed)?;
        d.set_item("trials", o.trials)?;
        d.set_item("trainer", &o.trainer)?;
        Ok(Some(d))
    }

    /// Warnings about the map itself (list of str): one if it did not converge in training.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.map.warnings.clone()
    }

    fn __repr__(&self) -> String {
        let verdict = match &self.map.verdict {
            Some(v) if v.converged => {
                format!("converged, final error {:.3}% of D", 100.0 * v.final_error)
            }
            Some(v) => format!(
                "NOT converged, final error {:.3}% of D",
                100.0 * v.final_error
            ),
            None => "not judged".into(),
        };
        format!(
            "Map(setup={:?}, lattice={:?}, joints={}, trials={}, {verdict})",
            self.map.setup.config.name,
            self.map.network.topology().lattice().shape(),
            self.map.network.joints(),
            self.map.network.stats().trials,
        )
    }
}

/// `np.asarray(obj, dtype=np.float64)`: the one conversion of every array argument.
fn float64_array<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    np.call_method("asarray", (obj,), Some(&kwargs))
}

/// The targets of `reach`: anything `np.asarray(obj, dtype=np.float64)` converts, of shape
/// (N, 3) or (3,), every coordinate finite.
fn targets_of(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 3]>> {
    let array = float64_array(obj).map_err(|e| {
        PyTypeError::new_err(format!(
            "targets must be convertible to a float64 array of shape (N, 3) or (3,) (what \
             np.asarray(targets, dtype=np.float64) accepts), got {}: {e}",
            obj.get_type()
                .name()
                .map_or_else(|_| "?".into(), |n| n.to_string())
        ))
    })?;
    let untyped = array.cast::<PyUntypedArray>()?;
    let shape = untyped.shape().to_vec();
    if !matches!(shape.as_slice(), [3] | [_, 3]) {
        return Err(PyValueError::new_err(format!(
            "targets must have shape (N, 3) or (3,) (x, y, z in metres), got {shape:?}"
        )));
    }
    let ro: PyReadonlyArrayDyn<'_, f64> = array.extract()?;
    let flat: Vec<f64> = ro.as_array().iter().copied().collect();
    flat.chunks_exact(3)
        .enumerate()
        .map(|(i, r)| {
            let p = [r[0], r[1], r[2]];
            if p.iter().all(|x| x.is_finite()) {
                Ok(p)
            } else {
                Err(PyValueError::new_err(format!(
                    "targets[{i}] = {p:?} is not a finite point"
                )))
            }
        })
        .collect()
}

/// The result of `Map.reach` for N targets: NumPy arrays, one row per target. The attributes
/// are arrays owned by this result (the same object on every access, not copies).
#[pyclass(name = "Reaches", module = "visuomotor_som", frozen)]
struct PyReaches {
    /// The targets, (N, 3) float64, metres.
    #[pyo3(get)]
    targets: Py<PyArray2<f64>>,
    /// The winning neuron of each target, (N,) int64 (-1 where the cameras did not see it).
    #[pyo3(get)]
    winner: Py<PyArray1<i64>>,
    /// The posture of the gross move (theta_s), (N, joints) float64, radians.
    #[pyo3(get)]
    gross: Py<PyArray2<f64>>,
    /// The posture the arm ends in, (N, joints) float64, radians.
    #[pyo3(get, name = "final")]
    final_posture: Py<PyArray2<f64>>,
    /// Where the end effector ends, (N, 3) float64, metres.
    #[pyo3(get)]
    position: Py<PyArray2<f64>>,
    /// |position - target|, (N,) float64, metres.
    #[pyo3(get)]
    error_m: Py<PyArray1<f64>>,
    /// The same as a fraction of the work space's size D, (N,) float64.
    #[pyo3(get)]
    error_d: Py<PyArray1<f64>>,
    /// The error after the gross move, (N,) float64, metres.
    #[pyo3(get)]
    gross_error_m: Py<PyArray1<f64>>,
    /// Whether a target has warnings, (N,) bool.
    #[pyo3(get)]
    flagged: Py<PyArray1<bool>>,
    /// What became of each target (list of N str): "reached", "target_unseen" (the arm did not
    /// move), "lost" (the cameras lost the end effector after the gross move) or
    /// "out_of_reach" (no posture within the joint limits gets there).
    #[pyo3(get)]
    status: Vec<&'static str>,
    /// The corrections each final posture holds, (N,) int64 (after an undone one).
    #[pyo3(get)]
    corrections: Py<PyArray1<i64>>,
    /// The error after each step, (N, corrections + 1) float64, metres: column 0 after the gross
    /// move, column k after the k-th correction; after the reach stopped, its final error.
    #[pyo3(get)]
    steps_error_m: Py<PyArray2<f64>>,
    /// Per target, what the user should know (list of N lists of str): the map did not converge,
    /// the target is outside the trained work space, below the table, out of the arm's reach,
    /// not seen by the cameras.
    #[pyo3(get)]
    warnings: Vec<Vec<String>>,
    /// The work space's size D, metres (float).
    #[pyo3(get)]
    d: f64,
}

impl PyReaches {
    /// The arrays of `rows`, one per target of `points`, reached with at most `k` corrections.
    fn new(
        py: Python<'_>,
        map: &reach::Map,
        points: &[[f64; 3]],
        rows: Vec<reaching::ReachReport>,
        k: usize,
    ) -> Self {
        let n = rows.len();
        let joints = map.network.joints();
        let nan1 = || Array1::<f64>::from_elem(n, f64::NAN);
        let nan2 = |w| Array2::<f64>::from_elem((n, w), f64::NAN);
        let mut winner = Array1::<i64>::from_elem(n, -1);
        let mut corrections = Array1::<i64>::zeros(n);
        let (mut gross, mut fine, mut position) = (nan2(joints), nan2(joints), nan2(3));
        let (mut error_m, mut error_d, mut gross_error_m) = (nan1(), nan1(), nan1());
        let mut steps = nan2(k + 1);
        let (mut warnings, mut status) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let as_i64 = |x: usize| i64::try_from(x).expect("a count fits in i64");
        for (i, r) in rows.into_iter().enumerate() {
            if let (Some(s), Some(p), Some(e), Some(ed), Some(g)) = (
                r.winner,
                r.final_position,
                r.error_m,
                r.error_fraction_of_d,
                r.gross_error_m,
            ) {
                winner[i] = as_i64(s);
                gross.row_mut(i).assign(&Array1::from(r.gross_posture));
                fine.row_mut(i).assign(&Array1::from(r.final_posture));
                position.row_mut(i).assign(&Array1::from(p.to_vec()));
                (error_m[i], error_d[i], gross_error_m[i]) = (e, ed, g);
                corrections[i] = as_i64(r.corrections);
                // A step the reach did not get to holds the error it ended with.
                for (j, cell) in steps.row_mut(i).iter_mut().enumerate() {
                    *cell = if j <= r.corrections { r.errors_m[j] } else { e };
                }
            }
            status.push(r.status.word());
            warnings.push(r.warnings);
        }
        let flagged: Array1<bool> = warnings.iter().map(|w| !w.is_empty()).collect();
        PyReaches {
            targets: Array2::from_shape_vec((n, 3), points.concat())
                .expect("3 numbers per target")
                .into_pyarray(py)
                .unbind(),
            winner: winner.into_pyarray(py).unbind(),
            gross: gross.into_pyarray(py).unbind(),
            final_posture: fine.into_pyarray(py).unbind(),
            position: position.into_pyarray(py).unbind(),
            error_m: error_m.into_pyarray(py).unbind(),
            error_d: error_d.into_pyarray(py).unbind(),
            gross_error_m: gross_error_m.into_pyarray(py).unbind(),
            flagged: flagged.into_pyarray(py).unbind(),
            status,
            corrections: corrections.into_pyarray(py).unbind(),
            steps_error_m: steps.into_pyarray(py).unbind(),
            warnings,
            d: map.setup.config.work_space.linear_dimension(),
        }
    }
}

#[pymethods]
impl PyReaches {
    fn __len__(&self) -> usize {
        self.warnings.len()
    }

    fn __repr__(&self) -> String {
        let flagged = self.warnings.iter().filter(|w| !w.is_empty()).count();
        format!(
            "Reaches({} targets, {flagged} with warnings)",
            self.warnings.len()
        )
    }
}

/// train(setup, seed=0, trials=None, progress=None, test=True) -> Map
///
/// Trains a fresh map of `setup` for `trials` trials (default: `setup.trials`) from `seed`
/// (int >= 0): the same initial map, targets and numbers as `vmc train --seed SEED --trials
/// TRIALS`, to the bit, and the same verdict (a diagnosis when it did not converge). With
/// `test`, the map is tested on the held-out targets as `vmc train` tests it (`Map.test_error`)
/// and judged on that.
///
/// The GIL is released while it trains, so other Python threads run. Every 1000 trials and
/// after the last, it takes the GIL back briefly: it calls `progress(done, total)` (any
/// callable; an exception it raises stops training and propagates) and checks for Ctrl-C
/// (KeyboardInterrupt stops training and propagates). Raises ValueError if trials is not
/// 1 ..= 100 000 000 or seed is negative, TypeError if either is not an int.
#[pyfunction]
#[pyo3(signature = (setup, seed = None, trials = None, progress = None, test = true))]
fn train(
    py: Python<'_>,
    setup: &Bound<'_, PySetup>,
    seed: Option<&Bound<'_, PyAny>>,
    trials: Option<&Bound<'_, PyAny>>,
    progress: Option<Py<PyAny>>,
    test: bool,
) -> PyResult<PyMap> {
    let setup = &setup.get().inner;
    let seed = seed.map_or(Ok(0), |s| whole(s, "seed", 0..=u64::MAX))?;
    let trials = match trials {
        Some(t) => whole(t, "trials", 1..=MAX_TRIALS)?,
        None => setup.config.trials,
    };
    if let Some(p) = &progress
        && !p.bind(py).is_callable()
    {
        return Err(PyTypeError::new_err(format!(
            "progress must be a callable progress(done, total) or None, got {}",
            p.bind(py).get_type().name()?
        )));
    }
    let trained = py.detach(|| {
        let flow = job::train(
            setup,
            seed,
            trials,
            &Keep {
                test: test.then(|| Plan::default_for(trials)),
                ..Keep::default()
            },
            TRAINER,
            CHECK_EVERY,
            |done| {
                let checked = Python::attach(|py| {
                    if let Some(p) = &progress {
                        p.call1(py, (done, trials))?;
                    }
                    py.check_signals()
                });
                match checked {
                    Ok(()) => ControlFlow::Continue(()),
                    Err(e) => ControlFlow::Break(e),
                }
            },
        )
        .map_err(|e| match e {
            runs::Error::Learner { source, .. } => {
                PyValueError::new_err(format!("the learner refused the setup: {source}"))
            }
            e => runs_error(e),
        })?;
        match flow {
            ControlFlow::Continue(t) => Ok(t),
            ControlFlow::Break(e) => Err(e),
        }
    })?;
    let file = trained.map;
    let r = trained.run;
    let map = reach::Map::new(r.trained, setup.clone(), file.origin, file.verdict);
    Ok(PyMap {
        map,
        curve: Some((r.errors, r.errors_gross)),
        test: trained.test,
    })
}

/// A whole-number argument in `range`: ValueError naming it when out of range (a negative int),
/// TypeError when it is not an int (a float, a bool, a string).
fn whole(
    obj: &Bound<'_, PyAny>,
    name: &str,
    range: std::ops::RangeInclusive<u64>,
) -> PyResult<u64> {
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an int, got bool"
        )));
    }
    let Ok(x) = obj.extract::<i128>() else {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an int, got {}",
            obj.get_type().name()?
        )));
    };
    u64::try_from(x)
        .ok()
        .filter(|x| range.contains(x))
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "{name} must be {} ..= {}, got {x}",
                range.start(),
                range.end()
            ))
        })
}

/// Martinetz, Ritter & Schulten's self-organising visuomotor controller, from Python.
///
/// A Kohonen map of neurons learns, with no teacher and no model of the arm, to move a simulated
/// redundant arm to where two cameras see a target. `Setup` is a validated config (a TOML file,
/// as `vmc` reads it), `train(setup, seed, trials)` trains a `Map` (the same numbers as
/// `vmc train`), `Map.reach(targets)` reaches an (N, 3) float64 array of targets, `Map.save` and
/// `Map.load` read and write `vmc`'s `map.json`. Arrays in and out are NumPy float64.
#[pymodule]
fn visuomotor_som(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySetup>()?;
    m.add_class::<PyMap>()?;
    m.add_class::<PyReaches>()?;
    m.add_class::<own::PyLearner>()?;
    m.add("WorldFailed", m.py().get_type::<own::WorldFailed>())?;
    m.add_function(wrap_pyfunction!(train, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("LEVEL", runs::measure::LEVEL)?;
    Ok(())
}
