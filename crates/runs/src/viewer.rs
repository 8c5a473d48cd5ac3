//! `viewer.html`: one self-contained page that shows a training run (`vmc view`, `vmc train
//! --view`, and `vmc reproduce` for the median seed of the paper's 5-joint variant).
//!
//! The page is the template `viewer.html` beside this file (plain JavaScript drawing SVG, no
//! library, no network access) with the run's data embedded as JSON: per snapshot
//! ([`crate::snapshots`]) the lattice in both camera images, the gross moves' end points, and
//! the arm's gross and final postures (joint positions, computed here from the snapshot's
//! postures with the arm of that trial) for the fixed targets; the run's learning curve; the
//! work space and its outline in the cameras. A slider and a play button step through the
//! snapshots. The same run gives the same bytes.

use std::path::Path;

use serde::Serialize;

use crate::Error;
use crate::config::Setup;
use crate::measure::error_at;
use crate::snapshots::{self, Snapshot, SnapshotFile};

/// The page's template; `/*DATA*/null` is replaced by the data.
const TEMPLATE: &str = include_str!("viewer.html");
/// Where the data goes in [`TEMPLATE`].
const SLOT: &str = "/*DATA*/null";

/// The viewer's file name in a run directory.
pub const FILE: &str = "viewer.html";

/// The learning curve's points: every this many trials (the windowed error around each).
pub(crate) const CURVE_EVERY: usize = 50;

#[derive(Serialize)]
struct Data {
    title: String,
    trials: u64,
    axis_labels: Vec<String>,
    /// `(axis, neurons)` per lattice line.
    lines: Vec<(usize, Vec<usize>)>,
    work_space: [[f64; 3]; 2],
    /// Per camera, the work space's edges in its image.
    outlines: [Vec<[[f64; 2]; 2]>; 2],
    targets: Vec<[f64; 3]>,
    curve: Curve,
    snapshots: Vec<ViewSnapshot>,
}

#[derive(Serialize)]
struct Curve {
    trials: Vec<usize>,
    /// Fractions of D; `None` where no trial of the window had an error.
    error: Vec<Option<f64>>,
    gross: Vec<Option<f64>>,
}

#[derive(Serialize)]
struct ViewSnapshot {
    trial: u64,
    w: Vec<[f64; 4]>,
    gross_end: Vec<[f64; 3]>,
    reaches: Vec<Option<ViewReach>>,
}

#[derive(Serialize)]
struct ViewReach {
    /// Joint positions `[base, shoulder, ..., end effector]` at the gross posture.
    gross: Vec<[f64; 3]>,
    /// The same after the fine move.
    fine: Vec<[f64; 3]>,
    error: f64,
}

/// Rounded to 0.1 mm or 1e-4 retina units: far below a pixel, and a third of the page's size.
fn r(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

fn r_all<const N: usize>(p: [f64; N]) -> [f64; N] {
    p.map(r)
}

/// Four significant digits (errors span decades).
fn sig(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(3 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

/// A learning curve's points: the windowed error every [`CURVE_EVERY`] trials and at the
/// last trial.
pub(crate) fn curve_points(errors: &[f64]) -> (Vec<usize>, Vec<f64>) {
    let n = errors.len();
    let mut ts: Vec<usize> = (0..n).step_by(CURVE_EVERY).collect();
    if n > 0 && ts.last() != Some(&(n - 1)) {
        ts.push(n - 1);
    }
    let values = ts.iter().map(|&t| error_at(errors, t)).collect();
    (ts, values)
}

/// The page for a run: its setup, snapshots and per-trial errors (fractions of D).
///
/// # Errors
/// [`Error::Options`] when the snapshots do not fit the setup (another lattice or arm) or
/// there are none; [`Error::Json`] if the data cannot be serialised.
pub fn html(
    setup: &Setup,
    file: &SnapshotFile,
    errors: &[f64],
    errors_gross: &[f64],
) -> Result<String, Error> {
    check_fits(setup, file)?;
    let snapshots = file
        .snapshots
        .iter()
        .map(|s| view_snapshot(setup, s))
        .collect::<Result<Vec<_>, Error>>()?;
    let (lo, hi) = setup.work_space_corners();
    let data = Data {
        title: format!(
            "{}, seed {}, {} trials",
            file.setup,
            file.seed,
            crate::format::thousands(file.trials)
        ),
        trials: file.trials,
        axis_labels: snapshots::axis_labels(setup.lattice.shape()),
        lines: snapshots::lattice_lines(&setup.lattice)
            .into_iter()
            .map(|l| (l.axis, l.nodes))
            .collect(),
        work_space: [lo.to_array(), hi.to_array()],
        outlines: snapshots::outlines(setup, 0).map(|segments| {
            segments
                .iter()
                .map(|[a, b]| [r_all([a.0, a.1]), r_all([b.0, b.1])])
                .collect()
        }),
        targets: file.targets.iter().map(|t| r_all(*t)).collect(),
        curve: curve(errors, errors_gross),
        snapshots,
    };
    // Inside <script>, "</" could close the element: JSON allows "<\/" for it.
    let json = serde_json::to_string(&data)?.replace("</", "<\\/");
    Ok(TEMPLATE.replacen(SLOT, &json, 1))
}

/// Checks that the run has snapshots and that they are of the setup's lattice.
fn check_fits(setup: &Setup, file: &SnapshotFile) -> Result<(), Error> {
    if file.snapshots.is_empty() {
        return Err(Error::Options("the run has no snapshots to show".into()));
    }
    if file.shape != setup.lattice.shape() {
        return Err(Error::Options(format!(
            "the snapshots' lattice {:?} is not the setup's {:?}",
            file.shape,
            setup.lattice.shape()
        )));
    }
    Ok(())
}

/// A snapshot as the page draws it: rounded, and its reaches' postures as joint positions of
/// the arm at the snapshot's trial.
fn view_snapshot(setup: &Setup, s: &Snapshot) -> Result<ViewSnapshot, Error> {
    let joints = setup.arm.joint_count();
    let arm = setup.arm_at(s.trial);
    let points = |theta: &[f64]| -> Result<Vec<[f64; 3]>, Error> {
        if theta.len() != joints {
            return Err(Error::Options(format!(
                "a posture of the snapshot of trial {} has {} angles; the arm has {joints} joints",
                s.trial,
                theta.len()
            )));
        }
        Ok(arm
            .joint_positions(theta)
            .iter()
            .map(|p| r_all(p.to_array()))
            .collect())
    };
    let reaches = s
        .reaches
        .iter()
        .map(|reach| {
            reach
                .as_ref()
                .map(|x| {
                    Ok(ViewReach {
                        gross: points(&x.gross)?,
                        fine: points(&x.fine)?,
                        error: sig(x.error),
                    })
                })
                .transpose()
        })
        .collect::<Result<_, Error>>()?;
    Ok(ViewSnapshot {
        trial: s.trial,
        w: s.w.iter().map(|w| r_all(*w)).collect(),
        gross_end: s.gross_end.iter().map(|p| r_all(*p)).collect(),
        reaches,
    })
}

/// The page's learning curve: both errors at [`curve_points`], four significant digits,
/// `None` where not a number.
fn curve(errors: &[f64], errors_gross: &[f64]) -> Curve {
    let (trials, error) = curve_points(errors);
    let (_, gross) = curve_points(errors_gross);
    let finite = |v: Vec<f64>| -> Vec<Option<f64>> {
        v.into_iter()
            .map(|x| x.is_finite().then(|| sig(x)))
            .collect()
    };
    Curve {
        trials,
        error: finite(error),
        gross: finite(gross),
    }
}

/// The page for the run in `dir` (as `vmc train` writes it): `map.json` for the setup,
/// `snapshots.json` and `learning_curve.csv`.
///
/// # Errors
/// [`Error::Io`] or [`Error::Map`] when a file is missing or unreadable (a run trained without
/// `--snapshots` or `--view` has no `snapshots.json`), and as [`html`].
pub fn of_run_dir(dir: &Path) -> Result<String, Error> {
    let loaded = crate::maps::load(&dir.join(crate::maps::FILE), None)?;
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read_to_string(&path).map_err(|source| Error::Io {
            action: "read",
            path,
            source,
        })
    };
    let problem = |name: &str, message: String| Error::Map {
        path: dir.join(name),
        message,
    };
    let path = dir.join(snapshots::FILE);
    if !path.exists() && dir.join(crate::maps::FILE).exists() {
        return Err(problem(
            snapshots::FILE,
            format!(
                "missing: this run kept no snapshots; train it again with `vmc train --view` (or \
                 `--snapshots 0,200,1000,{}`) to make the viewer",
                loaded.network.stats().trials
            ),
        ));
    }
    let file: SnapshotFile = serde_json::from_str(&read(snapshots::FILE)?)
        .map_err(|e| problem(snapshots::FILE, e.to_string()))?;
    if file.version != snapshots::VERSION {
        return Err(problem(
            snapshots::FILE,
            format!(
                "version {} is not the supported {}",
                file.version,
                snapshots::VERSION
            ),
        ));
    }
    let (errors, errors_gross) =
        read_learning_curve(&read(CURVE)?).map_err(|message| problem(CURVE, message))?;
    html(&loaded.setup, &file, &errors, &errors_gross)
}

/// `vmc train`'s learning curve's name.
const CURVE: &str = "learning_curve.csv";

/// The `error` and `error_gross` columns of `vmc train`'s `learning_curve.csv`.
fn read_learning_curve(text: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
    let mut lines = text.lines();
    if lines.next() != Some("trial,error,error_gross") {
        return Err("expected the header trial,error,error_gross".into());
    }
    let (mut errors, mut gross) = (Vec::new(), Vec::new());
    for (k, line) in lines.enumerate() {
        let bad = || {
            format!(
                "line {}: expected trial,error,error_gross, got {line:?}",
                k + 2
            )
        };
        let mut fields = line.split(',');
        let (_, e, g) = (fields.next(), fields.next(), fields.next());
        let parse = |f: Option<&str>| f.and_then(|f| f.parse::<f64>().ok()).ok_or_else(bad);
        errors.push(parse(e)?);
        gross.push(parse(g)?);
    }
    Ok((errors, gross))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_has_one_slot_and_loads_nothing() {
        assert_eq!(TEMPLATE.matches(SLOT).count(), 1);
        // The SVG namespace is a name, not an address the page loads.
        let page = TEMPLATE.replace("http://www.w3.org/2000/svg", "");
        for external in [
            "http",
            "<link",
            "src=",
            "fetch(",
            "XMLHttpRequest",
            "import ",
        ] {
            assert!(!page.contains(external), "the template loads {external}");
        }
    }

    #[test]
    fn numbers_are_rounded_for_the_page() {
        assert_eq!(r(0.123_456_7), 0.1235);
        assert_eq!(sig(0.003_141_59), 0.003142);
        assert_eq!(sig(12.345_67), 12.35);
        assert!(sig(f64::NAN).is_nan());
        let (ts, v) = curve_points(&[1.0; 120]);
        assert_eq!(ts, [0, 50, 100, 119]);
        assert_eq!(v, [1.0; 4]);
    }
}
