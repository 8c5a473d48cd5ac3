//! Map snapshots: the network kept at chosen trials of a run (`vmc train --snapshots`), for the
//! lattice unfolding (fig. 9) and the viewer.
//!
//! A snapshot does not hold the whole network (its `A` alone is 20 numbers per neuron): it holds
//! what the figure and the viewer show, computed from the network when the snapshot is taken,
//! in the world of the next trial ([`Setup::arm_at`], [`Setup::eyes_at`]):
//! every neuron's `w` and the end point of its gross move `x(theta_s)`, and the gross and final
//! postures the map (learning off) reaches for a few fixed targets (`viewer_targets`).
//!
//! Snapshots are taken through [`training::train_with`]'s observer: the run's trials, targets
//! and maps are the same with and without them.

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use simulated_world::Eyes;
use visuomotor::Network;
use world::ReachTrace;

use crate::Error;
use crate::config::Setup;
use crate::traced::Traced;
use crate::training::{self, Run, Step};

/// The snapshot file's name in a run directory.
pub const FILE: &str = "snapshots.json";

/// The version of [`SnapshotFile`]'s format.
pub const VERSION: u32 = 1;

/// `snapshots.json`: the snapshots of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SnapshotFile {
    /// [`VERSION`].
    pub version: u32,
    /// The config's name.
    pub setup: String,
    /// The run's seed.
    pub seed: u64,
    /// The run's trials.
    pub trials: u64,
    /// The lattice's shape (e.g. `[7, 12, 4]`); neuron `k` is the lattice's node `k`.
    pub shape: Vec<usize>,
    /// The fixed targets of [`Snapshot::reaches`] (metres).
    pub targets: Vec<[f64; 3]>,
    /// The snapshots, by trial.
    pub snapshots: Vec<Snapshot>,
}

/// The map after `trial` trials.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Snapshot {
    /// Trials done (0: the initial map, before any learning).
    pub trial: u64,
    /// Per neuron, `w = (u1, v1, u2, v2)`.
    pub w: Vec<[f64; 4]>,
    /// Per neuron, the end effector at its gross posture, `x(theta_s)` (metres).
    pub gross_end: Vec<[f64; 3]>,
    /// Per fixed target, what the map reaches (learning off); `None` when the cameras do not see
    /// the target.
    pub reaches: Vec<Option<SnapshotReach>>,
}

/// One fixed target reached by a snapshot's map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SnapshotReach {
    /// The winner `s`.
    pub winner: usize,
    /// The gross posture `theta_s` (radians).
    pub gross: Vec<f64>,
    /// The posture after the fine move (radians).
    pub fine: Vec<f64>,
    /// `|x - x_f| / D`.
    pub error: f64,
}

/// The trials of `--snapshots`, checked against a run of `trials` trials: sorted, each at most
/// `trials` (0 is the initial map), no trial twice.
///
/// # Errors
/// [`Error::Options`] naming `--snapshots` for an empty list, a duplicate or a trial beyond
/// the run.
pub fn validate(list: &[u64], trials: u64) -> Result<Vec<u64>, Error> {
    if list.is_empty() {
        return Err(Error::Options(
            "--snapshots needs at least one trial (e.g. --snapshots 0,200,1000,10000)".into(),
        ));
    }
    let mut sorted = list.to_vec();
    sorted.sort_unstable();
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(Error::Options(format!(
            "--snapshots lists trial {} twice; give each trial once",
            w[0]
        )));
    }
    if let Some(&beyond) = sorted.last().filter(|&&t| t > trials) {
        return Err(Error::Options(format!(
            "--snapshots: trial {beyond} is beyond the run's {trials} trials (0 ..= {trials}: \
             0 is the initial map, k the map after k trials)"
        )));
    }
    Ok(sorted)
}

/// [`validate`] of the command line's `--snapshots` text, trials separated by commas
/// (`0,200,1000,10000`).
///
/// # Errors
/// [`Error::Options`] naming `--snapshots` for an item that is not a whole number, and as
/// [`validate`].
pub fn parse(list: &str, trials: u64) -> Result<Vec<u64>, Error> {
    let items = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<u64>().map_err(|_| {
                Error::Options(format!(
                    "--snapshots: {s:?} is not a trial (a whole number, e.g. 0,200,1000)"
                ))
            })
        })
        .collect::<Result<Vec<u64>, Error>>()?;
    validate(&items, trials)
}

/// The snapshots the viewer shows when none are asked for: 0, 10, 20, 50, 100, 200, ... up to
/// and including `trials`.
pub fn default_trials(trials: u64) -> Vec<u64> {
    crate::measure::one_two_five(10, trials)
}

/// The viewer's fixed targets: the work space's centre and four points of a tetrahedron inside
/// it (at 20% and 80% of each side), spread over all three axes.
pub(crate) fn viewer_targets(setup: &Setup) -> Vec<DVec3> {
    let (lo, hi) = setup.work_space_corners();
    let at = |f: [f64; 3]| lo + (hi - lo) * DVec3::from_array(f);
    vec![
        at([0.5, 0.5, 0.5]),
        at([0.2, 0.2, 0.2]),
        at([0.8, 0.2, 0.8]),
        at([0.2, 0.8, 0.8]),
        at([0.8, 0.8, 0.2]),
    ]
}

/// The snapshot of `net` after `trial` trials of the run of `seed`.
pub fn take(setup: &Setup, net: &Network, trial: u64, targets: &[DVec3], seed: u64) -> Snapshot {
    let d = setup.config.work_space.linear_dimension();
    let mut world = Traced::new(setup.world_at(trial, ChaCha8Rng::seed_from_u64(0), seed));
    let mut out = ReachTrace::default();
    let reaches = targets
        .iter()
        .map(|&x| {
            world.clear_moves();
            let u = world.world.eyes().see(x);
            training::paper_reach(net, &mut world, u, &mut out).then(|| {
                let fine = world.moves()[out.kept()]
                    .position
                    .expect("a simulated move");
                SnapshotReach {
                    winner: out.winner.expect("the map's winner"),
                    gross: out.posture(0).to_vec(),
                    fine: out.final_posture().to_vec(),
                    error: (x - fine).length() / d,
                }
            })
        })
        .collect();
    let arm = world.world.body();
    Snapshot {
        trial,
        w: (0..net.node_count()).map(|s| net.w_in_retina(s)).collect(),
        gross_end: (0..net.node_count())
            .map(|s| arm.end_effector(net.theta(s)).to_array())
            .collect(),
        reaches,
    }
}

/// Takes the snapshots of a run as it goes: [`Recorder::observe`] after every trial (from
/// [`training::train_with`]'s observer), then [`Recorder::finish`] with the run.
pub(crate) struct Recorder<'s> {
    setup: &'s Setup,
    seed: u64,
    at: Vec<u64>,
    targets: Vec<DVec3>,
    taken: Vec<Snapshot>,
}

impl<'s> Recorder<'s> {
    /// A recorder of the snapshots of the run of `seed` after the trials `at` (as [`validate`]
    /// returns them).
    pub fn new(setup: &'s Setup, at: Vec<u64>, seed: u64) -> Self {
        Recorder {
            targets: viewer_targets(setup),
            setup,
            seed,
            at,
            taken: Vec::new(),
        }
    }

    /// After a trial: takes the snapshot of `step.t + 1` trials if asked for.
    pub fn observe(&mut self, step: &Step<'_>) {
        let done = step.t + 1;
        if self.at.binary_search(&done).is_ok() {
            self.taken
                .push(take(self.setup, step.net, done, &self.targets, self.seed));
        }
    }

    /// The file, with the initial map's snapshot (trial 0) if asked for.
    pub fn finish(mut self, run: &Run) -> SnapshotFile {
        if self.at.first() == Some(&0) {
            let initial = take(self.setup, &run.initial, 0, &self.targets, self.seed);
            self.taken.insert(0, initial);
        }
        SnapshotFile {
            version: VERSION,
            setup: self.setup.config.name.clone(),
            seed: run.seed,
            trials: run.errors.len() as u64,
            shape: self.setup.lattice.shape().to_vec(),
            targets: self.targets.iter().map(|t| t.to_array()).collect(),
            snapshots: self.taken,
        }
    }
}

/// [`training::train`], keeping the snapshots after the trials `at` (as [`validate`] returns them).
pub fn train(
    setup: &Setup,
    params: visuomotor::LearningParams,
    seed: u64,
    trials: u64,
    at: Vec<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Run, SnapshotFile), visuomotor::VisuomotorError> {
    let mut recorder = Recorder::new(setup, at, seed);
    let run = training::train_with(setup, params, seed, trials, |step, _, _| {
        recorder.observe(step);
        training::report_progress(step, trials, progress);
        std::ops::ControlFlow::<std::convert::Infallible>::Continue(())
    })?;
    let std::ops::ControlFlow::Continue(run) = run;
    let file = recorder.finish(&run);
    Ok((run, file))
}

/// The lattice's lines: for each axis, the neurons along it with the other coordinates fixed.
pub(crate) fn lattice_lines(lattice: &som_lattice::Lattice) -> Vec<figures::LatticeLine> {
    let (shape, strides) = (lattice.shape(), lattice.strides());
    let mut lines = Vec::new();
    for axis in 0..lattice.dims() {
        for start in 0..lattice.len() {
            if lattice.coords(start)[axis] == 0 && shape[axis] > 1 {
                lines.push(figures::LatticeLine {
                    axis,
                    nodes: (0..shape[axis])
                        .map(|i| start + i * strides[axis])
                        .collect(),
                });
            }
        }
    }
    lines
}

/// The legend of each lattice axis: `lattice axis 1 (7 neurons)`.
pub fn axis_labels(shape: &[usize]) -> Vec<String> {
    shape
        .iter()
        .enumerate()
        .map(|(a, n)| format!("lattice axis {} ({n} neurons)", a + 1))
        .collect()
}

/// The work-space box's twelve edges in each camera's image (without the retina's bounds; an
/// edge with a corner behind a camera is left out): segments `[(u, v), (u, v)]`.
pub fn outlines(setup: &Setup, trial: u64) -> [Vec<[(f64, f64); 2]>; 2] {
    let eyes = setup.eyes_at(trial);
    let (lo, hi) = setup.work_space_corners();
    let corner = |k: usize| {
        DVec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        )
    };
    let edges: Vec<(usize, usize)> = (0..8)
        .flat_map(|a| [1, 2, 4].map(move |bit| (a, a | bit)))
        .filter(|(a, b)| a != b)
        .collect();
    [eyes.left, eyes.right].map(|camera| {
        let camera = camera.without_retina();
        let image = |k| camera.project(corner(k)).ok().map(|p| (p.x, p.y));
        edges
            .iter()
            .filter_map(|&(a, b)| Some([image(a)?, image(b)?]))
            .collect()
    })
}

/// Fig. 9 from a run's snapshots (those of `file` at `trials`, each of which it must hold).
///
/// # Errors
/// [`Error::Options`] when `file` lacks a snapshot of `trials`; [`Error::Figure`] when the
/// figure cannot be drawn.
pub fn unfolding_figure(
    setup: &Setup,
    file: &SnapshotFile,
    trials: &[u64],
) -> Result<String, Error> {
    let stages = trials
        .iter()
        .map(|&t| {
            let s = file
                .snapshots
                .iter()
                .find(|s| s.trial == t)
                .ok_or_else(|| Error::Options(format!("no snapshot of trial {t}")))?;
            Ok(figures::UnfoldingStage {
                title: stage_title(t),
                w: s.w.clone(),
                gross_end: s.gross_end.iter().map(|p| DVec3::from_array(*p)).collect(),
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    figures::unfolding(&figures::Unfolding {
        stages,
        lines: lattice_lines(&setup.lattice),
        axis_labels: axis_labels(setup.lattice.shape()),
        work_space: setup.work_space_corners(),
        outlines: outlines(setup, 0),
    })
    .map_err(|source| Error::Figure {
        file: FIGURE,
        source,
    })
}

/// Fig. 9's file name.
pub const FIGURE: &str = "fig9_unfolding.svg";

/// A column's title: `initial map` or `after 1 000 trials`.
pub(crate) fn stage_title(trial: u64) -> String {
    if trial == 0 {
        "initial map".into()
    } else {
        format!("{} trials", crate::format::thousands(trial))
    }
}

/// The early trial fig. 9 shows: the paper's "5% after 200 trials".
pub(crate) const UNFOLDING_EARLY: u64 = 200;

/// The trial between [`UNFOLDING_EARLY`] and the end that fig. 9 shows.
pub(crate) const UNFOLDING_MIDDLE: u64 = 1000;

/// The trials fig. 9 shows for a run of `trials` trials: the initial map, `UNFOLDING_EARLY`,
/// `UNFOLDING_MIDDLE` and the last trial (those within the run).
pub fn unfolding_trials(trials: u64) -> Vec<u64> {
    let mut at: Vec<u64> = [0, UNFOLDING_EARLY, UNFOLDING_MIDDLE, trials]
        .into_iter()
        .filter(|&t| t <= trials)
        .collect();
    at.sort_unstable();
    at.dedup();
    at
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_list_is_sorted_and_checked_against_the_run() {
        assert_eq!(validate(&[1000, 0, 200], 1000).unwrap(), [0, 200, 1000]);
        let e = validate(&[0, 200, 200], 1000).unwrap_err().to_string();
        assert!(e.contains("--snapshots") && e.contains("200 twice"), "{e}");
        let e = validate(&[0, 2000], 1000).unwrap_err().to_string();
        assert!(e.contains("--snapshots") && e.contains("2000") && e.contains("1000 trials"));
        assert!(
            validate(&[], 1000)
                .unwrap_err()
                .to_string()
                .contains("--snapshots")
        );
    }

    #[test]
    fn default_snapshots_run_one_two_five_up_to_the_last_trial() {
        assert_eq!(
            default_trials(10_000),
            [0, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000]
        );
        assert_eq!(default_trials(150), [0, 10, 20, 50, 100, 150]);
        assert_eq!(default_trials(5), [0, 5]);
    }
}
