//! One training run from a setup to its files: what `vmc train` and the Python `train` both do.
//! [`train`] runs the trials (stoppable by its caller) and keeps what was asked besides the map
//! and the learning curve: diagnostics, snapshots; [`write()`] puts the run into a directory.

use std::io::Write;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use visuomotor::MapFile;

use crate::Error;
use crate::config::Setup;
use crate::diagnose::{self, Diagnosis, Tracer};
use crate::files::{create_dir, write_atomic, write_bytes};
use crate::snapshots::{self, Recorder, SnapshotFile};
use crate::test_protocol::{self, Plan, TestCurve, Tester};
use crate::training::{self, Run};
use crate::{maps, plots, viewer};

/// What to keep of a run besides its map and learning curve.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Keep {
    /// The map's order and the singular values of `J_v A_s`, every
    /// [`EVERY`](diagnose::EVERY) trials (`Tracer`).
    pub diagnostics: bool,
    /// The maps after these trials ([`snapshots::validate`]d: ascending, each at most the run's).
    pub snapshots: Option<Vec<u64>>,
    /// Test the map at checkpoints ([`test_protocol`]); the verdict is judged on it.
    pub test: Option<Plan>,
}

/// A finished run and what was kept of it.
#[derive(Clone, Debug)]
pub struct Trained {
    /// The run: its per-trial errors and the initial and trained networks.
    pub run: Run,
    /// The map file: the trained network, its origin and its verdict.
    pub map: MapFile,
    /// The diagnoses, if kept.
    pub diagnostics: Option<Vec<Diagnosis>>,
    /// The snapshots, if kept.
    pub snapshots: Option<SnapshotFile>,
    /// The test curve, if tested.
    pub test: Option<TestCurve>,
}

/// Trains a fresh map of `setup` (its config's learning parameters) for `trials` trials from
/// `seed`, keeping what `keep` asks; `trainer` names the trainer in the map's origin.
/// `check(done)` is called every `every` trials and after the last; a `Break` stops the run
/// there and is returned. The same setup, seed and trials give the same map whatever is kept.
pub fn train<B>(
    setup: &Setup,
    seed: u64,
    trials: u64,
    keep: &Keep,
    trainer: &str,
    every: u64,
    mut check: impl FnMut(u64) -> ControlFlow<B>,
) -> Result<ControlFlow<B, Trained>, Error> {
    let every = every.max(1);
    let mut tracer = keep.diagnostics.then(|| Tracer::new(setup, seed, trials));
    let mut recorder = keep
        .snapshots
        .clone()
        .map(|at| Recorder::new(setup, at, seed));
    let mut tester = keep.test.clone().map(|plan| Tester::new(setup, plan, seed));
    let params = setup.config.learning.clone();
    let flow = training::train_with(setup, params, seed, trials, |step, errors, gross| {
        if let Some(t) = &mut tracer {
            t.observe(step, errors, gross);
        }
        if let Some(r) = &mut recorder {
            r.observe(step);
        }
        if let Some(t) = &mut tester {
            t.observe(step);
        }
        let done = step.t + 1;
        if done.is_multiple_of(every) || done == trials {
            check(done)
        } else {
            ControlFlow::Continue(())
        }
    })
    .map_err(|source| Error::Learner {
        context: format!("{}: seed {seed}", setup.config.name),
        source,
    })?;
    let run = match flow {
        ControlFlow::Break(b) => return Ok(ControlFlow::Break(b)),
        ControlFlow::Continue(run) => run,
    };
    let test = tester.map(|t| t.finish(&run));
    let map = maps::map_file(setup, &run, test.as_ref(), trainer)?;
    Ok(ControlFlow::Continue(Trained {
        test,
        snapshots: recorder.map(|r| r.finish(&run)),
        diagnostics: tracer.map(Tracer::finish),
        map,
        run,
    }))
}

/// What to write of a run besides `learning_curve.csv` and `map.json` (and `test_error.csv`,
/// `diagnostics.csv` and `snapshots.json` when they were kept).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Extras {
    /// Draw the run's figures into this directory ([`plots::write`]).
    pub plot: Option<PathBuf>,
    /// Write `viewer.html` (needs snapshots).
    pub view: bool,
}

/// Writes a trained run into `dir` (created if missing): `learning_curve.csv`, `map.json`, and
/// what was kept and asked for. Returns the files written, in order.
pub fn write(
    dir: &Path,
    setup: &Setup,
    trained: &Trained,
    extras: &Extras,
) -> Result<Vec<PathBuf>, Error> {
    create_dir(dir)?;
    let run = &trained.run;
    let mut written = Vec::new();
    let mut streamed =
        |name: &str,
         write: &dyn Fn(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>|
         -> Result<(), Error> {
            let path = dir.join(name);
            write_atomic(&path, |w| write(w))?;
            written.push(path);
            Ok(())
        };
    // Streamed: a long run is never held as text.
    streamed(CURVE, &|w| {
        crate::files::write_learning_curve(w, &run.errors, &run.errors_gross)
    })?;
    let map = trained.map.to_json();
    streamed(maps::FILE, &|w| w.write_all(map.as_bytes()))?;
    if let Some(trace) = &trained.diagnostics {
        streamed(DIAGNOSTICS, &|w| {
            diagnose::write_csv(w, trace.iter().map(|d| (run.seed, d)))
        })?;
    }
    if let Some(curve) = &trained.test {
        let d = setup.config.work_space.linear_dimension();
        streamed(TEST, &|w| test_protocol::write_csv(w, curve, d))?;
    }
    if let Some(file) = &trained.snapshots {
        let json = serde_json::to_string(file)?;
        streamed(snapshots::FILE, &|w| w.write_all(json.as_bytes()))?;
    }
    if let Some(plot) = &extras.plot {
        written.extend(plots::write(
            plot,
            setup,
            run,
            trained.test.as_ref(),
            trained.snapshots.as_ref(),
        )?);
    }
    if extras.view {
        let file = trained.snapshots.as_ref().ok_or_else(|| {
            Error::Options("viewer.html needs snapshots: keep some (--snapshots)".into())
        })?;
        let html = viewer::html(setup, file, &run.errors, &run.errors_gross)?;
        let path = dir.join(viewer::FILE);
        write_bytes(&path, html.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}

/// The per-trial learning curve's file name.
pub(crate) const CURVE: &str = "learning_curve.csv";
/// The diagnostics' file name.
pub(crate) const DIAGNOSTICS: &str = "diagnostics.csv";
/// The test curve's file name.
pub(crate) const TEST: &str = "test_error.csv";
