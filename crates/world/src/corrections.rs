//! ReachTrace with learning off and as many visual corrections as help, for any learner: a gross
//! move, then corrections `theta_k = theta_{k-1} + dtheta_k` that the learner computes from what
//! the cameras saw after the last step, each clamped into the joint limits, each undone (when
//! asked) if it does not bring what the cameras see closer to the target.

use crate::{Call, Image, World, WorldError, observe_move};

/// How many corrections a reach makes after its gross move, and when it stops earlier.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corrections {
    /// At most this many corrections (1: one fine move, the paper's reach; 0: the gross move
    /// alone).
    pub max: usize,
    /// Stop once the observed error `|u - v|` is at most this (in the learner's image
    /// coordinates); `None`: never stop for it.
    pub tolerance: Option<f64>,
    /// Stop when a correction does not shrink the observed error `|u - v|` (or loses sight of
    /// the end effector), and undo it: the arm ends at the step it saw closest to the target,
    /// never worse than its gross move as the cameras see it. A poorly learnt correction can
    /// make iterated corrections diverge; this rule keeps that from happening.
    pub undo_when_worse: bool,
}

impl Corrections {
    /// The paper's reach: one fine move, eq. (1), kept whatever it gives.
    pub const PAPER: Corrections = Corrections {
        max: 1,
        tolerance: None,
        undo_when_worse: false,
    };

    /// At most `max` corrections, each undone when it does not shrink `|u - v|`.
    pub const fn up_to(max: usize) -> Corrections {
        Corrections {
            max,
            tolerance: None,
            undo_when_worse: true,
        }
    }
}

/// Why a reach stopped where it did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Stop {
    /// It made every correction it was allowed.
    #[default]
    Done,
    /// The observed error was within the tolerance.
    Tolerance,
    /// A correction did not shrink the observed error; it was undone.
    NoProgress,
    /// The cameras did not see the end effector after a move; a correction was undone, or (after
    /// the gross move) none could be made.
    Unseen,
}

/// What a reach with corrections did, step by step: step 0 is the gross move, step `k` the
/// `k`-th correction. Images are in the learner's coordinates. Buffers are reused from reach to
/// reach.
#[derive(Clone, Debug, Default)]
pub struct ReachTrace {
    /// The target's image.
    pub u: Image,
    /// The learner's unit whose output every step used (the Kohonen map's winning neuron), if
    /// it has one.
    pub winner: Option<usize>,
    /// Why the reach stopped.
    pub stop: Stop,
    joints: usize,
    /// Every executed step's posture, `joints` angles each.
    postures: Vec<f64>,
    seen: Vec<Option<Image>>,
    kept: usize,
    /// The step after which the reach decided to stop early (`None`: it did not).
    stopped_at: Option<usize>,
    /// The correction being made (scratch).
    step: Vec<f64>,
}

impl ReachTrace {
    /// The steps executed, the gross move included (an undone correction was executed too).
    pub fn steps(&self) -> usize {
        self.seen.len()
    }
    /// The posture after step `k`.
    pub fn posture(&self, k: usize) -> &[f64] {
        &self.postures[k * self.joints..(k + 1) * self.joints]
    }
    /// What the cameras saw after step `k` (`None`: not seen), in the learner's coordinates.
    pub fn seen(&self, k: usize) -> Option<Image> {
        self.seen[k]
    }
    /// The step whose posture the arm ends in.
    pub fn kept(&self) -> usize {
        self.kept
    }
    /// The posture the arm ends in.
    pub fn final_posture(&self) -> &[f64] {
        self.posture(self.kept)
    }
    /// The step the same reach would end in if it were allowed at most `max` corrections: the
    /// corrections do not depend on how many are allowed, so one reach with many answers for
    /// every smaller number.
    pub fn kept_within(&self, max: usize) -> usize {
        match self.stopped_at {
            Some(at) if at <= max => self.kept,
            _ => max.min(self.kept),
        }
    }

    /// Runs a reach in `world` for the target seen at `u` (learner coordinates): the gross move
    /// to `gross`, then up to `corrections.max` corrections, `correction(k, v, dtheta)` writing
    /// the `k`-th step from what the cameras saw after the last kept step (`v`, learner
    /// coordinates). Every posture is clamped into the world's joint limits; `view` turns a
    /// world's image into the learner's coordinates; `trial` names the learner's counter in a
    /// world's error. After an error `self` holds the steps made so far.
    ///
    /// # Errors
    /// When the world fails or answers a non-finite image.
    #[allow(clippy::too_many_arguments)]
    pub fn run<W: World + ?Sized>(
        &mut self,
        world: &mut W,
        u: Image,
        gross: &[f64],
        corrections: &Corrections,
        trial: u64,
        view: impl Fn(&Image) -> Image,
        mut correction: impl FnMut(usize, &Image, &mut [f64]),
    ) -> Result<(), WorldError> {
        let n = gross.len();
        self.start(u, n);
        let limits = world.joint_limits();
        self.postures.extend_from_slice(gross);
        clamp_into(&mut self.postures[..n], limits);
        let seen = observe_move(world, &self.postures[..n], trial, Call::Gross)?;
        self.seen.push(seen.map(|v| view(&v)));
        // The observed error after the last step kept (computed once per step).
        let mut last_error = self.seen[0].map(|v| distance(&self.u, &v));
        for k in 1..=corrections.max {
            let (Some(v), Some(error)) = (self.seen[k - 1], last_error) else {
                self.stop_at(k - 1, k - 1, Stop::Unseen);
                return Ok(());
            };
            if corrections.tolerance.is_some_and(|tol| error <= tol) {
                self.stop_at(k - 1, k - 1, Stop::Tolerance);
                return Ok(());
            }
            self.step.resize(n, 0.0);
            correction(k, &v, &mut self.step);
            self.postures.extend_from_within((k - 1) * n..k * n);
            let theta = &mut self.postures[k * n..];
            for (t, d) in theta.iter_mut().zip(&self.step) {
                *t += d;
            }
            clamp_into(theta, world.joint_limits());
            let seen = observe_move(world, &self.postures[k * n..], trial, Call::Correction(k))?;
            self.seen.push(seen.map(|v| view(&v)));
            let error_k = self.seen[k].map(|v_k| distance(&self.u, &v_k));
            let worse = match error_k {
                None => Some(Stop::Unseen),
                Some(e) => (e >= error).then_some(Stop::NoProgress),
            };
            match worse {
                Some(stop) if corrections.undo_when_worse => {
                    self.stop_at(k, k - 1, stop);
                    return Ok(());
                }
                _ => self.kept = k,
            }
            last_error = error_k;
        }
        Ok(())
    }

    /// A reach that did not start: the target was not seen (the arm did not move).
    pub fn unseen_target(&mut self, joints: usize) {
        self.start([f64::NAN; 4], joints);
        self.stop = Stop::Unseen;
    }

    fn start(&mut self, u: Image, joints: usize) {
        self.u = u;
        self.joints = joints;
        self.stop = Stop::Done;
        self.postures.clear();
        self.seen.clear();
        self.kept = 0;
        self.stopped_at = None;
    }

    fn stop_at(&mut self, k: usize, kept: usize, stop: Stop) {
        self.stopped_at = Some(k);
        self.kept = kept;
        self.stop = stop;
    }
}

/// `|x - y|` between two images.
#[inline]
pub fn distance(x: &Image, y: &Image) -> f64 {
    let d = [x[0] - y[0], x[1] - y[1], x[2] - y[2], x[3] - y[3]];
    d.iter().map(|d| d * d).sum::<f64>().sqrt()
}

/// Clamps every angle of `theta` into its joint's `[lo, hi]` (no limits: untouched); whether
/// any moved.
#[inline]
pub fn clamp_into(theta: &mut [f64], limits: Option<&[[f64; 2]]>) -> bool {
    let Some(limits) = limits else {
        return false;
    };
    let mut moved = false;
    for (t, &[lo, hi]) in theta.iter_mut().zip(limits) {
        let c = t.clamp(lo, hi);
        moved |= c != *t;
        *t = c;
    }
    moved
}
