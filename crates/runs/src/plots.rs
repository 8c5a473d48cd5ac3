//! The figures of one training run (`vmc train --plot DIR`): its learning curve, its postures
//! along the work-space diagonal (as Fig. 3) and, when snapshots were taken, its lattice
//! unfolding (fig. 9).

use std::path::{Path, PathBuf};

use crate::Error;
use crate::config::Setup;
use crate::files::{create_dir, write_bytes};
use crate::measure::PosturePath;
use crate::snapshots::{self, SnapshotFile};
use crate::test_protocol::{Checkpoint, TestCurve};
use crate::training::Run;
use crate::viewer::curve_points;
use figures::PostureStage;

/// The learning curve's file name.
pub(crate) const CURVE: &str = "learning_curve.svg";
/// The posture paths' file name.
pub const POSTURES: &str = "postures.svg";

/// The run's learning curve: the training error after the fine and after the gross move (the
/// windowed error every 50 trials, in % of D) and, when the run was tested, the median test
/// error after one and after the most corrections at its checkpoints, against trial,
/// logarithmic error axis.
///
/// # Errors
/// [`Error::Figure`] when it cannot be drawn (e.g. no trial had an error).
pub fn learning_curve(
    run: &Run,
    test: Option<&TestCurve>,
    d: f64,
    title: &str,
) -> Result<String, Error> {
    let line = |label: &str, errors: &[f64]| {
        let (ts, values) = curve_points(errors);
        figures::Line {
            label: label.into(),
            trials: ts.iter().map(|&t| t as f64).collect(),
            values: values.iter().map(|v| 100.0 * v).collect(),
            dashed: false,
        }
    };
    figures::traces(&[figures::TracePanel {
        title: title.into(),
        y_desc: "error (% of work-space size)".into(),
        scale: figures::Scale::Log,
        lines: [
            line("training, after the fine move", &run.errors),
            line("training, after the gross move", &run.errors_gross),
        ]
        .into_iter()
        .chain(test.into_iter().flat_map(|t| test_lines(t, d)))
        .collect(),
        references: Vec::new(),
        kinds: None,
    }])
    .map_err(|source| Error::Figure {
        file: CURVE,
        source,
    })
}

/// A test curve's median error after one and after the most corrections, dashed, in % of `d`
/// (the initial map's checkpoint left out: it is off a log axis's useful range).
fn test_lines(t: &TestCurve, d: f64) -> Vec<figures::Line> {
    let k_max = t.checkpoints.first().map_or(1, |c| c.by_k.len() - 1);
    let at: Vec<&Checkpoint> = t.checkpoints.iter().filter(|c| c.trial > 0).collect();
    [1, k_max]
        .into_iter()
        .map(|k| figures::Line {
            label: format!("test, {}", crate::format::corrections(k)),
            trials: at.iter().map(|c| c.trial as f64).collect(),
            values: at.iter().map(|c| 100.0 * c.at(k).median_m / d).collect(),
            dashed: true,
        })
        .collect()
}

/// The snapshots fig. 9 shows of a run: all of them when there are at most five, else those
/// of [`snapshots::unfolding_trials`] when all were taken, else five spread evenly.
pub(crate) fn figure_trials(file: &SnapshotFile) -> Vec<u64> {
    let taken: Vec<u64> = file.snapshots.iter().map(|s| s.trial).collect();
    if taken.len() <= 5 {
        return taken;
    }
    let preferred = snapshots::unfolding_trials(file.trials);
    if preferred.iter().all(|t| taken.contains(t)) {
        return preferred;
    }
    let last = taken.len() - 1;
    (0..5).map(|k| taken[k * last / 4]).collect()
}

/// Draws the run's figures into `dir`; returns the files written.
///
/// # Errors
/// [`Error::Reference`] when the pseudo-inverse path fails, [`Error::Figure`] when a figure
/// cannot be drawn, [`Error::Io`] when a file cannot be written.
pub fn write(
    dir: &Path,
    setup: &Setup,
    run: &Run,
    test: Option<&TestCurve>,
    snapshots: Option<&SnapshotFile>,
) -> Result<Vec<PathBuf>, Error> {
    create_dir(dir)?;
    let trials = run.errors.len() as u64;
    let title = format!(
        "{}, seed {}, {} trials",
        setup.config.name,
        run.seed,
        crate::format::thousands(trials)
    );
    let d = setup.config.work_space.linear_dimension();
    let mut files = vec![(CURVE, learning_curve(run, test, d, &title)?)];
    let paths = crate::measure::paths_of(setup, run).map_err(|source| Error::Reference {
        context: format!("seed {}", run.seed),
        source,
    })?;
    let postures =
        postures_view(setup, run.seed, trials, &paths).map_err(|source| Error::Figure {
            file: POSTURES,
            source,
        })?;
    files.push((POSTURES, postures));
    if let Some(file) = snapshots {
        let svg = snapshots::unfolding_figure(setup, file, &figure_trials(file))?;
        files.push((snapshots::FIGURE, svg));
    }
    let mut written = Vec::new();
    for (name, svg) in files {
        let path = dir.join(name);
        write_bytes(&path, svg.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}

/// Fig. 3 of one run: its initial and trained map's postures along the work-space diagonal
/// and the pseudo-inverse reference's; `vmc train --plot` draws it for its run.
pub fn postures_view(
    setup: &Setup,
    seed: u64,
    trials: u64,
    paths: &crate::measure::Paths,
) -> Result<String, figures::FigureError> {
    let arm = &setup.arm;
    let stage = |title: String, p: &PosturePath| PostureStage {
        title,
        // A target the map could not reach (unseen) has no posture to draw.
        postures: p
            .postures
            .iter()
            .filter(|t| t.iter().all(|x| x.is_finite()))
            .map(|t| arm.joint_positions(t))
            .collect(),
    };
    let stages = [
        stage(format!("initial (seed {seed})"), &paths.initial),
        stage(format!("trained, {trials} trials"), &paths.trained),
        stage("pseudo-inverse".into(), &paths.pseudo_inverse),
    ];
    figures::posture_paths(&stages, setup.work_space_corners())
}

/// Fig. 1 of any setup: the arm at `posture`, the cameras and the work space (side and top
/// view); `vmc check --plot` draws it for a config.
pub fn setup_view(setup: &Setup, posture: &[f64]) -> Result<String, figures::FigureError> {
    let eyes = &setup.eyes;
    let look = |d: &stereo_vision::CameraDescription| glam::DVec3::from_array(d.look_at);
    let desc = eyes.description();
    figures::scene(&figures::Scene {
        arm: setup.arm.joint_positions(posture),
        cameras: vec![
            ("camera 1".into(), eyes.left.position(), look(&desc.left)),
            ("camera 2".into(), eyes.right.position(), look(&desc.right)),
        ],
        work_space: setup.work_space_corners(),
    })
}

/// A posture to show a setup in: the middle of each range of the config's initial postures
/// (convex: yaw, shoulder, then every bend; around a home posture: the home posture).
pub fn middle_posture(setup: &Setup) -> Vec<f64> {
    match &setup.postures {
        kinematics::PostureSampler::Convex(p) => {
            let mid = |r: [f64; 2]| 0.5 * (r[0] + r[1]);
            let mut theta = vec![mid(p.yaw), mid(p.shoulder)];
            theta.resize(setup.arm.joint_count(), mid(p.bend));
            theta
        }
        kinematics::PostureSampler::Home(h) => h.home.clone(),
    }
}
