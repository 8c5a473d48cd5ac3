//! A world the user brings, from Python: [`PyWorld`] turns any object with the world's methods
//! into a [`world::World`] (and, with `truth()`, a [`world::GroundTruth`]); [`PyLearner`] is the
//! Kohonen-map controller in such a world: made from the world's images, trained through it
//! (`train`), driven move by move by a loop the user owns (`ask`, `tell`), tested on the world's
//! held-out targets, saved and loaded.

use std::ops::ControlFlow;
use std::path::PathBuf;

use glam::DVec3;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArrayDyn, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use runs::driver::{self, Curve, MapSpec, OwnWorld, WorldDescription};
use visuomotor::{MapFile, Network, Next, Origin, TrialRecord};
use world::{Corrections, GroundTruth, Image, ReachTrace, Target, World, WorldError};

pyo3::create_exception!(
    visuomotor_som,
    WorldFailed,
    PyRuntimeError,
    "A world's call failed or answered what is not an image; the message names the call and the trial, `__cause__` is the world's own exception (if it raised). The learner keeps every trial learnt before."
);

/// The trainer's name in the origin of a map made here.
const TRAINER: &str = concat!(
    "visuomotor_som ",
    env!("CARGO_PKG_VERSION"),
    " (Python, own world)"
);

/// A call of a Python world that raised, or answered what the protocol does not allow.
#[derive(Debug)]
pub(crate) struct CallError {
    method: &'static str,
    err: PyErr,
}

impl std::fmt::Display for CallError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "world.{}: {}", self.method, self.err)
    }
}

impl std::error::Error for CallError {}

/// A Python object as a [`World`]: `joint_limits`, `image_scale`, `target(held_out)`,
/// `move(posture)`, and optionally `truth()`. The GIL is held for its life.
pub(crate) struct PyWorld<'py> {
    obj: Bound<'py, PyAny>,
    description: WorldDescription,
    has_truth: bool,
    target: Option<DVec3>,
    effector: Option<DVec3>,
}

impl<'py> PyWorld<'py> {
    /// Reads what `obj` says of itself; a missing or malformed attribute raises naming it.
    pub(crate) fn new(obj: &Bound<'py, PyAny>) -> PyResult<Self> {
        for method in ["target", "move"] {
            let ok = obj.getattr(method).is_ok_and(|m| m.is_callable());
            if !ok {
                return Err(PyTypeError::new_err(format!(
                    "world.{method}: expected a method (the world protocol: target(held_out=None) \
                     and move(posture), each returning 4 numbers or None; joint_limits; \
                     image_scale; optionally truth()), got none on {}",
                    obj.get_type().name()?
                )));
            }
        }
        let limits = obj.getattr("joint_limits").map_err(|_| {
            PyTypeError::new_err(
                "world.joint_limits: expected an (n, 2) array of [lo, hi] radians per joint, got none",
            )
        })?;
        let limits = rows(
            &limits,
            2,
            "world.joint_limits",
            "[lo, hi] radians per joint",
        )?;
        let scale = obj.getattr("image_scale").map_err(|_| {
            PyTypeError::new_err(
                "world.image_scale: expected a float, the cameras' focal length in image units \
                 (pixels for cameras that answer in pixels), got none",
            )
        })?;
        let image_scale: f64 = scale.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "world.image_scale: expected a float, got {}",
                scale
                    .get_type()
                    .name()
                    .map_or_else(|_| "?".into(), |n| n.to_string())
            ))
        })?;
        let joint_limits: Vec<[f64; 2]> = limits.iter().map(|r| [r[0], r[1]]).collect();
        let world = Self {
            has_truth: obj.getattr("truth").is_ok_and(|m| m.is_callable()),
            obj: obj.clone(),
            description: WorldDescription {
                joints: joint_limits.len(),
                joint_limits: Some(joint_limits),
                image_scale,
            },
            target: None,
            effector: None,
        };
        world::check_world(&world).map_err(|e| PyValueError::new_err(format!("world.{e}")))?;
        Ok(world)
    }

    pub(crate) fn description(&self) -> &WorldDescription {
        &self.description
    }

    /// The world's `home` attribute, if it has one.
    fn home(&self) -> PyResult<Option<Vec<f64>>> {
        match self.obj.getattr("home") {
            Ok(h) if !h.is_none() => Ok(Some(
                rows(&h, 1, "world.home", "one angle per joint")?.concat(),
            )),
            _ => Ok(None),
        }
    }

    fn call(
        &self,
        method: &'static str,
        args: impl IntoPyObjectArgs<'py>,
    ) -> Result<Bound<'py, PyAny>, CallError> {
        self.obj
            .call_method1(method, args)
            .map_err(|err| CallError { method, err })
    }

    /// `world.truth()`, cached, when the world has it.
    fn refresh_truth(&mut self) -> Result<(), CallError> {
        if !self.has_truth {
            return Ok(());
        }
        let t = self.call("truth", ())?;
        if t.is_none() {
            (self.target, self.effector) = (None, None);
            return Ok(());
        }
        let pair: (Bound<'py, PyAny>, Bound<'py, PyAny>) = t.extract().map_err(|_| CallError {
            method: "truth",
            err: PyTypeError::new_err(
                "expected (target, effector), each 3 numbers (metres) or None, or None",
            ),
        })?;
        let point = |p: &Bound<'py, PyAny>, what: &str| -> Result<Option<DVec3>, CallError> {
            if p.is_none() {
                return Ok(None);
            }
            let v = rows(p, 3, what, "x, y, z in metres, or None").map_err(|err| CallError {
                method: "truth",
                err,
            })?;
            Ok(Some(DVec3::from_slice(&v[0])))
        };
        self.target = point(&pair.0, "truth()[0] (the target)")?;
        self.effector = point(&pair.1, "truth()[1] (the end effector)")?;
        Ok(())
    }
}

/// Pythons arguments for [`PyWorld::call`].
trait IntoPyObjectArgs<'py>: pyo3::call::PyCallArgs<'py> {}
impl<'py, T: pyo3::call::PyCallArgs<'py>> IntoPyObjectArgs<'py> for T {}

impl World for PyWorld<'_> {
    type Error = CallError;

    fn joint_count(&self) -> usize {
        self.description.joints
    }
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        self.description.joint_limits.as_deref()
    }
    fn image_scale(&self) -> f64 {
        self.description.image_scale
    }

    fn target(&mut self, which: Target) -> Result<Option<Image>, CallError> {
        let held_out = match which {
            Target::Training => None,
            Target::HeldOut(i) => Some(i),
        };
        let answer = self.call("target", (held_out,))?;
        let u = image(&answer).map_err(|err| CallError {
            method: "target",
            err,
        })?;
        self.refresh_truth()?;
        Ok(u)
    }

    fn move_to(&mut self, posture: &[f64]) -> Result<Option<Image>, CallError> {
        let p = PyArray1::from_slice(self.obj.py(), posture);
        let answer = self.call("move", (p,))?;
        let v = image(&answer).map_err(|err| CallError {
            method: "move",
            err,
        })?;
        self.refresh_truth()?;
        Ok(v)
    }
}

impl GroundTruth for PyWorld<'_> {
    fn target_position(&self) -> Option<DVec3> {
        self.target
    }
    fn effector_position(&self) -> Option<DVec3> {
        self.effector
    }
}

/// An answer of the world: `None`, or 4 numbers (shape (4,) or (2, 2): each camera's x, y).
/// Non-finite numbers pass here: the learner refuses them, naming the call and the trial.
fn image(obj: &Bound<'_, PyAny>) -> PyResult<Option<Image>> {
    if obj.is_none() {
        return Ok(None);
    }
    let v = numbers(obj, "an image")?;
    if v.len() != 4 {
        return Err(PyValueError::new_err(format!(
            "expected 4 numbers (x_left, y_left, x_right, y_right) or None, got {} numbers",
            v.len()
        )));
    }
    Ok(Some([v[0], v[1], v[2], v[3]]))
}

/// `obj` as float64 numbers (anything `np.asarray(obj, dtype=np.float64)` takes), flattened.
fn numbers(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(ro) = obj.extract::<PyReadonlyArrayDyn<'_, f64>>() {
        return Ok(ro.as_array().iter().copied().collect());
    }
    let array = crate::float64_array(obj).map_err(|e| {
        PyTypeError::new_err(format!(
            "expected {what}: numbers np.asarray(..., dtype=np.float64) accepts, got {}: {e}",
            obj.get_type()
                .name()
                .map_or_else(|_| "?".into(), |n| n.to_string())
        ))
    })?;
    let ro: PyReadonlyArrayDyn<'_, f64> = array.extract()?;
    Ok(ro.as_array().iter().copied().collect())
}

/// `obj` as rows of `width` finite numbers ((N, width), or (width,) for one row).
fn rows(obj: &Bound<'_, PyAny>, width: usize, name: &str, each: &str) -> PyResult<Vec<Vec<f64>>> {
    let v = numbers(obj, name)?;
    let shape = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.shape().to_vec(),
        Err(_) => vec![v.len() / width.max(1), width],
    };
    let fits = v.len().is_multiple_of(width)
        && !v.is_empty()
        && shape.iter().product::<usize>() == v.len();
    if !fits {
        return Err(PyValueError::new_err(format!(
            "{name}: expected rows of {width} numbers ({each}), got {} numbers",
            v.len()
        )));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name}: expected finite numbers ({each}), got {} at index {i}",
            v[i]
        )));
    }
    Ok(v.chunks_exact(width).map(<[f64]>::to_vec).collect())
}

/// A world's failure as Python sees it: the world's own KeyboardInterrupt as it is, anything
/// else a `WorldFailed` naming the call and the trial, its cause the world's exception.
fn world_error(py: Python<'_>, e: WorldError) -> PyErr {
    let cause = e
        .source_error()
        .and_then(|s| s.downcast_ref::<CallError>())
        .map(|c| c.err.clone_ref(py));
    if let Some(c) = &cause
        && c.is_instance_of::<PyKeyboardInterrupt>(py)
    {
        return c.clone_ref(py);
    }
    let err = WorldFailed::new_err(e.to_string());
    err.set_cause(py, cause);
    err
}

/// The learning recipe of a map made here: "robust" (`configs/robust-5dof.toml`), "adaptive"
/// (`configs/adaptive-5dof.toml`: the robust recipe that follows later changes of the body or
/// the cameras), "paper" (`configs/redundant-5dof.toml`), or a config file whose `[lattice]`
/// and `[learning]` are taken.
fn spec_for(recipe: &str, home: Vec<f64>, spread: f64, trials: u64) -> PyResult<MapSpec> {
    const PAPER: &str = include_str!("../../../configs/redundant-5dof.toml");
    const ADAPTIVE: &str = include_str!("../../../configs/adaptive-5dof.toml");
    let mut spec = MapSpec::robust(home);
    spec.spread = spread;
    let config = match recipe {
        "robust" => return Ok(spec.planned_for(trials)),
        "paper" => runs::config::Config::parse(PAPER, "redundant-5dof.toml".as_ref()),
        "adaptive" => runs::config::Config::parse(ADAPTIVE, "adaptive-5dof.toml".as_ref()),
        path => runs::config::Config::load(path.as_ref()),
    }
    .map_err(crate::config_error)?;
    spec.lattice = config.config.lattice.shape;
    spec.learning = config.config.learning;
    spec.trials = config.config.trials;
    Ok(spec.planned_for(trials))
}

/// The Kohonen-map controller in a world of one's own.
#[pyclass(name = "Learner", module = "visuomotor_som")]
pub(crate) struct PyLearner {
    net: Network,
    own: OwnWorld,
    seed: u64,
    rec: TrialRecord,
    curve: Curve,
    /// The move asked for last (`ask` or `tell`), for the message of a bad answer.
    asked: Option<world::Call>,
}

impl PyLearner {
    fn file(&self) -> MapFile {
        let mut file = self.net.to_map_file();
        file.origin = Some(Origin {
            setup: self.own.to_toml(),
            seed: self.seed,
            trials: self.net.stats().trials,
            trainer: TRAINER.into(),
        });
        file
    }

    fn limits(&self) -> Option<&[[f64; 2]]> {
        self.own.world.joint_limits.as_deref()
    }

    /// A user's image: `None` or 4 finite numbers; otherwise a ValueError naming `what`.
    fn user_image(&self, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Option<Image>> {
        let u = image(obj).map_err(|e| {
            PyValueError::new_err(format!("trial {}, {what}: {e}", self.net.stats().trials))
        })?;
        if let Some(u) = u
            && !u.iter().all(|x| x.is_finite())
        {
            return Err(PyValueError::new_err(format!(
                "trial {}, {what}: expected 4 finite numbers or None, got {u:?}",
                self.net.stats().trials
            )));
        }
        Ok(u)
    }
}

#[pymethods]
impl PyLearner {
    /// Learner(joint_limits, image_scale, home, images, seed=0, spread=0.3, recipe="robust", trials=10000)
    ///
    /// A fresh map for a world described by `joint_limits` ((n, 2) radians), `image_scale` (the
    /// cameras' focal length in image units) and `home` (n radians: the initial postures spread
    /// `spread` rad around it, within the limits), its w the images of targets the world showed
    /// (`images`: (neurons, 4), one per neuron: 336 for the paper's lattice). `recipe`: "robust"
    /// (the default), "adaptive", "paper", or the path of a config whose [lattice] and
    /// [learning] are used.
    /// For a loop you own (`ask`, `tell`); `Learner.for_world(world)` takes the images from a
    /// world object.
    #[new]
    #[pyo3(signature = (joint_limits, image_scale, home, images, seed = 0, spread = 0.3, recipe = "robust", trials = 10_000))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        joint_limits: &Bound<'_, PyAny>,
        image_scale: f64,
        home: &Bound<'_, PyAny>,
        images: &Bound<'_, PyAny>,
        seed: u64,
        spread: f64,
        recipe: &str,
        trials: u64,
    ) -> PyResult<Self> {
        let limits: Vec<[f64; 2]> = rows(joint_limits, 2, "joint_limits", "[lo, hi] radians")?
            .iter()
            .map(|r| [r[0], r[1]])
            .collect();
        let home = rows(home, 1, "home", "one angle per joint")?.concat();
        let images = rows(images, 4, "images", "4 numbers per image")?;
        let mut shown = Shown {
            description: WorldDescription {
                joints: limits.len(),
                joint_limits: Some(limits),
                image_scale,
            },
            images: images.iter().map(|r| [r[0], r[1], r[2], r[3]]).collect(),
            next: 0,
        };
        world::check_world(&shown).map_err(PyValueError::new_err)?;
        let spec = spec_for(recipe, home, spread, trials)?;
        let nodes = som_lattice_len(&spec.lattice);
        if shown.images.len() != nodes {
            return Err(PyValueError::new_err(format!(
                "images: expected one image per neuron ({nodes} for the lattice {:?}), got {}",
                spec.lattice,
                shown.images.len()
            )));
        }
        let net = spec
            .network(&mut shown, seed)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self::made(net, shown.description, spec, seed))
    }

    /// Learner.for_world(world, seed=0, home=None, spread=0.3, recipe="robust", trials=10000) -> Learner
    ///
    /// A fresh map for `world` (the world protocol; see the module's docs): its w the images of
    /// the first targets the world shows (one per neuron), its initial postures within `spread`
    /// rad of `home` (default: the world's `home` attribute, else the middle of its limits).
    /// Raises TypeError/ValueError naming a missing or malformed attribute, WorldFailed when
    /// the world fails.
    #[staticmethod]
    #[pyo3(signature = (world, seed = 0, home = None, spread = 0.3, recipe = "robust", trials = 10_000))]
    fn for_world(
        py: Python<'_>,
        world: &Bound<'_, PyAny>,
        seed: u64,
        home: Option<&Bound<'_, PyAny>>,
        spread: f64,
        recipe: &str,
        trials: u64,
    ) -> PyResult<Self> {
        let mut w = PyWorld::new(world)?;
        let home = match home {
            Some(h) => rows(h, 1, "home", "one angle per joint")?.concat(),
            None => match w.home()? {
                Some(h) => h,
                None => (w.joint_limits().expect("a Python world has limits").iter())
                    .map(|[lo, hi]| 0.5 * (lo + hi))
                    .collect(),
            },
        };
        let spec = spec_for(recipe, home, spread, trials)?;
        let net = spec.network(&mut w, seed).map_err(|e| match e {
            visuomotor::InitError::World(e) => world_error(py, e),
            e => PyValueError::new_err(e.to_string()),
        })?;
        Ok(Self::made(net, w.description().clone(), spec, seed))
    }

    /// train(world, trials, progress=None, every=100) -> None
    ///
    /// Learns `trials` trials in `world`: each a training target the world shows
    /// (`world.target()`), the gross and the fine move (`world.move(...)`, and a probe while
    /// the recipe asks for one), then eqs. (3)-(6). The learning curve grows by a row a trial
    /// (`learning_curve`). Every `every` trials and after the last it calls `progress(done,
    /// total)` (the learner itself is busy then: read it after `train` returns); Ctrl-C is
    /// checked after every trial. A world that raises, or answers what is
    /// not 4 finite numbers or None, raises WorldFailed naming the call and the trial (its
    /// `__cause__` the world's exception); the map keeps every trial learnt before it.
    #[pyo3(signature = (world, trials, progress = None, every = 100))]
    fn train(
        &mut self,
        py: Python<'_>,
        world: &Bound<'_, PyAny>,
        trials: u64,
        progress: Option<Py<PyAny>>,
        every: u64,
    ) -> PyResult<()> {
        let mut w = self.world(world)?;
        let every = every.max(1);
        let flow = driver::train_in(&mut self.net, &mut w, trials, &mut self.curve, 1, |done| {
            let checked = (|| {
                if let Some(p) = &progress
                    && (done.is_multiple_of(every) || done == trials)
                {
                    p.call1(py, (done, trials))?;
                }
                py.check_signals()
            })();
            match checked {
                Ok(()) => ControlFlow::Continue(()),
                Err(e) => ControlFlow::Break(e),
            }
        })
        .map_err(|e| world_error(py, e))?;
        match flow {
            ControlFlow::Continue(()) => Ok(()),
            ControlFlow::Break(e) => Err(e),
        }
    }

    /// ask(target) -> posture or None
    ///
    /// Begins a learning trial for a target the cameras see at `target` (4 numbers in the
    /// world's image units, or None when they do not see it): the gross posture to move to (a
    /// new (n,) float64 array), or None when the trial is over already (an unseen target,
    /// counted). Then move the arm there and `tell(image)` what the cameras see. Beginning a
    /// trial abandons one under way.
    fn ask<'py>(
        &mut self,
        py: Python<'py>,
        target: &Bound<'_, PyAny>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let u = self.user_image(target, "ask(target)")?;
        let limits = self.own.world.joint_limits.clone();
        let next = self.net.begin_trial(u, limits.as_deref(), &mut self.rec);
        // `next` borrows the record: copy the posture out before touching `self` again.
        let (posture, call) = match next {
            Next::Move { posture, call } => (Some(posture.to_vec()), Some(call)),
            Next::Done(_) => (None, None),
        };
        self.asked = call;
        Ok(posture.map(|p| PyArray1::from_vec(py, p)))
    }

    /// tell(seen) -> posture or None
    ///
    /// Tells the trial under way where the cameras saw the end effector after the move it asked
    /// for (4 numbers, world units; None when they did not see it): the next posture to move to
    /// (the fine move, then a probe while the recipe asks for one), or None when the trial is
    /// over and learnt. Raises RuntimeError when no move was asked for, ValueError (naming the
    /// trial and the move) for what is not 4 finite numbers or None (the trial stays under way:
    /// tell again).
    fn tell<'py>(
        &mut self,
        py: Python<'py>,
        seen: &Bound<'_, PyAny>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let Some(call) = self.asked else {
            return Err(PyRuntimeError::new_err(
                "tell(seen) without a move asked for: begin a trial with ask(target) first",
            ));
        };
        let v = self.user_image(seen, &format!("tell(seen) after {call}"))?;
        let next = self
            .net
            .tell(v, &mut self.rec)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let (posture, call) = match next {
            Next::Move { posture, call } => (Some(posture.to_vec()), Some(call)),
            Next::Done(_) => (None, None),
        };
        self.asked = call;
        Ok(posture.map(|p| PyArray1::from_vec(py, p)))
    }

    /// reach(world, target, corrections=3) -> dict
    ///
    /// Reaches the target the cameras see at `target` (world units) in `world` with learning
    /// off: the gross move, then up to `corrections` visual corrections, each undone when it
    /// does not bring what the cameras see closer. A dict: "final" (n,) the posture the arm
    /// ends in, "kept" the corrections it holds, "stop" why it stopped ("done", "no_progress",
    /// "lost"), "postures" (steps, n), "seen" (steps, 4) what the cameras saw after each step
    /// (NaN: unseen), "image_error" (steps,) |target - seen| in image units, "error_m" (steps,)
    /// metres (NaN without `world.truth()`).
    #[pyo3(signature = (world, target, corrections = 3))]
    fn reach<'py>(
        &self,
        py: Python<'py>,
        world: &Bound<'py, PyAny>,
        target: &Bound<'_, PyAny>,
        corrections: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let Some(u) = self.user_image(target, "reach(target)")? else {
            return Err(PyValueError::new_err(
                "reach(target): expected the target's image (4 numbers), got None",
            ));
        };
        let w = self.world(world)?;
        let mut traced = runs::traced::Traced::new(w);
        let mut out = ReachTrace::default();
        self.net
            .reach_corrected(&mut traced, &u, &Corrections::up_to(corrections), &mut out)
            .map_err(|e| world_error(py, e))?;
        let n = self.net.joints();
        let steps = out.steps();
        let moves = traced.moves();
        let postures: Vec<f64> = (0..steps).flat_map(|k| out.posture(k).to_vec()).collect();
        let seen: Vec<f64> = moves
            .iter()
            .flat_map(|m| m.seen.unwrap_or([f64::NAN; 4]))
            .collect();
        let image_error: Array1<f64> = moves
            .iter()
            .map(|m| m.seen.map_or(f64::NAN, |v| world::distance(&u, &v)))
            .collect();
        let error_m: Array1<f64> = moves
            .iter()
            .map(|m| match (traced.world.target_position(), m.position) {
                (Some(x), Some(p)) => (x - p).length(),
                _ => f64::NAN,
            })
            .collect();
        let d = PyDict::new(py);
        d.set_item("final", PyArray1::from_slice(py, out.final_posture()))?;
        d.set_item("kept", out.kept())?;
        d.set_item("stop", stop_word(out.stop))?;
        d.set_item(
            "postures",
            Array2::from_shape_vec((steps, n), postures)
                .expect("n a step")
                .into_pyarray(py),
        )?;
        d.set_item(
            "seen",
            Array2::from_shape_vec((steps, 4), seen)
                .expect("4 a step")
                .into_pyarray(py),
        )?;
        d.set_item("image_error", image_error.into_pyarray(py))?;
        d.set_item("error_m", error_m.into_pyarray(py))?;
        Ok(d)
    }

    /// test(world, targets=100, corrections=3) -> dict
    ///
    /// The test protocol on the world's own held-out targets (`world.target(i)`, i = 0 ..
    /// targets), learning off, up to `corrections` corrections each undone when it does not
    /// help: per k = 0 .. corrections (column k; 0 the gross move) the median, 90th percentile
    /// and worst error in the images ("image_median", "image_p90", "image_worst", image units)
    /// and, with `world.truth()`, in metres ("median_m", "p90_m", "worst_m", NaN without),
    /// "within_1mm", "unseen" (targets the cameras did not see) and "lost" (targets whose end
    /// effector the cameras did not see after the gross move: no correction was made).
    #[pyo3(signature = (world, targets = 100, corrections = 3))]
    fn test<'py>(
        &self,
        py: Python<'py>,
        world: &Bound<'py, PyAny>,
        targets: usize,
        corrections: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut w = self.world(world)?;
        let trial = self.net.stats().trials;
        let c = runs::test_protocol::test_map(&self.net, &mut w, targets, corrections, trial)
            .map_err(|e| world_error(py, e))?;
        let d = PyDict::new(py);
        let col = |f: &dyn Fn(usize) -> f64| -> Array1<f64> { (0..=corrections).map(f).collect() };
        d.set_item("image_median", col(&|k| c.image[k].median).into_pyarray(py))?;
        d.set_item("image_p90", col(&|k| c.image[k].p90).into_pyarray(py))?;
        d.set_item("image_worst", col(&|k| c.image[k].worst).into_pyarray(py))?;
        d.set_item("median_m", col(&|k| c.by_k[k].median_m).into_pyarray(py))?;
        d.set_item("p90_m", col(&|k| c.by_k[k].p90_m).into_pyarray(py))?;
        d.set_item("worst_m", col(&|k| c.by_k[k].worst_m).into_pyarray(py))?;
        d.set_item(
            "within_1mm",
            col(&|k| c.by_k[k].within_1mm).into_pyarray(py),
        )?;
        d.set_item("unseen", c.unseen)?;
        d.set_item("lost", c.lost)?;
        d.set_item("trial", trial)?;
        Ok(d)
    }

    /// save(path) -> None
    ///
    /// Writes the map as JSON (the network, and as its origin the world's description and how
    /// the map was made), atomically.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        runs::files::write_bytes(&path, self.file().to_json().as_bytes()).map_err(crate::runs_error)
    }

    /// to_json() -> str
    ///
    /// The map file's text, exactly what `save` writes.
    fn to_json(&self) -> String {
        self.file().to_json()
    }

    /// Learner.load(path) -> Learner
    ///
    /// A map written by `Learner.save`. Raises FileNotFoundError/OSError if it cannot be read,
    /// ValueError if it is not such a map file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let json = runs::config::read_file(&path).map_err(crate::config_error)?;
        Self::from_json(&json)
    }

    /// Learner.from_json(text) -> Learner
    ///
    /// The map of `to_json`'s text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let file = MapFile::from_json(text).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let origin = file.origin.clone().ok_or_else(|| {
            PyValueError::new_err(
                "not a map of a world of its own: it has no origin (load it with Map.load)",
            )
        })?;
        let own = OwnWorld::from_toml(&origin.setup).ok_or_else(|| {
            PyValueError::new_err(
                "not a map of a world of its own: its origin is a config (load it with Map.load)",
            )
        })?;
        let net = Network::from_map_file(file).map_err(|e| PyValueError::new_err(e.to_string()))?;
        if net.joints() != own.world.joints {
            return Err(PyValueError::new_err(format!(
                "the map has {} joints, its world {}",
                net.joints(),
                own.world.joints
            )));
        }
        Ok(Self {
            net,
            own,
            seed: origin.seed,
            rec: TrialRecord::default(),
            curve: Curve::default(),
            asked: None,
        })
    }

    /// The number of joints (int).
    #[getter]
    fn joint_count(&self) -> usize {
        self.net.joints()
    }

    /// The number of neurons (int).
    #[getter]
    fn neuron_count(&self) -> usize {
        self.net.node_count()
    }

    /// The trials learnt (int; the schedules' position).
    #[getter]
    fn trials(&self) -> u64 {
        self.net.stats().trials
    }

    /// The world's image scale the map divides every image by (float).
    #[getter]
    fn image_scale(&self) -> f64 {
        self.net.image_scale()
    }

    /// The joints' limits the map was made with ((n, 2) float64, a copy).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray2<f64>>> {
        let l = self.limits()?;
        let flat: Vec<f64> = l.iter().flatten().copied().collect();
        Some(
            Array2::from_shape_vec((l.len(), 2), flat)
                .expect("pairs")
                .into_pyarray(py),
        )
    }

    /// The learning curve of the trials `train` ran in this process: a new (trials, 2) float64
    /// array, column 0 the error in the images after the fine move |u - v_f| (image units),
    /// column 1 in metres (NaN without `world.truth()`); NaN where a camera did not see.
    #[getter]
    fn learning_curve<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let c = &self.curve;
        let flat: Vec<f64> = c
            .image
            .iter()
            .zip(&c.metres)
            .flat_map(|(&a, &b)| [a, b])
            .collect();
        Array2::from_shape_vec((c.image.len(), 2), flat)
            .expect("two numbers a trial")
            .into_pyarray(py)
    }

    fn __repr__(&self) -> String {
        format!(
            "Learner(joints={}, lattice={:?}, trials={}, image_scale={})",
            self.net.joints(),
            self.own.map.lattice,
            self.net.stats().trials,
            self.net.image_scale()
        )
    }
}

impl PyLearner {
    fn made(net: Network, world: WorldDescription, map: MapSpec, seed: u64) -> Self {
        Self {
            net,
            own: OwnWorld { world, map },
            seed,
            rec: TrialRecord::default(),
            curve: Curve::default(),
            asked: None,
        }
    }

    /// `obj` as a world, checked to be the world this map was made for.
    fn world<'py>(&self, obj: &Bound<'py, PyAny>) -> PyResult<PyWorld<'py>> {
        let w = PyWorld::new(obj)?;
        let (mine, theirs) = (&self.own.world, w.description());
        if mine.joints != theirs.joints || mine.image_scale != theirs.image_scale {
            return Err(PyValueError::new_err(format!(
                "world: the map was made for {} joints and image_scale {}, this world has {} and {}",
                mine.joints, mine.image_scale, theirs.joints, theirs.image_scale
            )));
        }
        Ok(w)
    }
}

fn stop_word(stop: world::Stop) -> &'static str {
    match stop {
        world::Stop::Done => "done",
        world::Stop::Tolerance => "tolerance",
        world::Stop::NoProgress => "no_progress",
        world::Stop::Unseen => "lost",
    }
}

fn som_lattice_len(shape: &[usize]) -> usize {
    shape.iter().product()
}

/// The images a caller showed, as a world for [`MapSpec::network`] (which only looks).
struct Shown {
    description: WorldDescription,
    images: Vec<Image>,
    next: usize,
}

impl World for Shown {
    type Error = std::convert::Infallible;
    fn joint_count(&self) -> usize {
        self.description.joints
    }
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        self.description.joint_limits.as_deref()
    }
    fn image_scale(&self) -> f64 {
        self.description.image_scale
    }
    fn target(&mut self, _: Target) -> Result<Option<Image>, Self::Error> {
        let u = self.images.get(self.next).copied();
        self.next += 1;
        Ok(u)
    }
    fn move_to(&mut self, _: &[f64]) -> Result<Option<Image>, Self::Error> {
        Ok(None)
    }
}
