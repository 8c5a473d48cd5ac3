//! Reaching with learning off and as many visual corrections as help: the gross move to the
//! winner's `theta_s`, then eq. (1)'s fine move `theta_1 = theta_s + A_s (u - v_i)`, then, with
//! the same `A_s` and what the eyes saw after the last move, `theta_k = theta_{k-1} + A_s (u -
//! v_{k-1})`. Each step is clamped into the joint limits. The map is not touched.

use glam::DVec3;
use world::{Body, Eyes};

use super::{Network, Skip, clamp_into};
use crate::equations::{self, sub4};
use crate::params::Rule;
use crate::topology::Topology;
use crate::whitening::Whitened;

/// How many corrections a reach makes after its gross move, and when it stops earlier.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corrections {
    /// At most this many corrections (1: eq. (1)'s fine move alone, the paper's reach; 0: the
    /// gross move alone).
    pub max: usize,
    /// Stop once the observed retinal error `|u - v|` is at most this (retina units); `None`:
    /// never stop for it.
    pub tolerance: Option<f64>,
    /// Stop when a correction does not shrink the observed error `|u - v|` (or loses sight of
    /// the end effector), and undo it: the arm ends at the step it saw closest to the target,
    /// never worse than its gross move as the eyes see it. A poorly learnt `A_s` can make
    /// iterated corrections diverge; this rule keeps that from happening.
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
    /// The eyes did not see the end effector after a move; a correction was undone, or (after
    /// the gross move) none could be made.
    Unseen,
}

/// What a reach with corrections did, step by step: step 0 is the gross move, step `k` the
/// `k`-th correction. The true positions are the world's, for the caller's error measurement;
/// the controller used only what the eyes saw. Buffers are reused from reach to reach.
#[derive(Clone, Debug, Default)]
pub struct Reaching {
    /// The 3-D target.
    pub target: DVec3,
    /// Its retinal image.
    pub u: [f64; 4],
    /// The winner `s`, whose `theta_s` and `A_s` every step used.
    pub winner: usize,
    /// Why the reach stopped.
    pub stop: Stop,
    joints: usize,
    /// Every executed step's posture, `joints` angles each.
    postures: Vec<f64>,
    positions: Vec<DVec3>,
    seen: Vec<Option<[f64; 4]>>,
    kept: usize,
    /// The step after which the reach decided to stop early (`None`: it did not).
    stopped_at: Option<usize>,
    /// The correction being made (scratch).
    step: Vec<f64>,
}

impl Reaching {
    /// The steps executed, the gross move included (an undone correction was executed too).
    pub fn steps(&self) -> usize {
        self.positions.len()
    }
    /// The posture after step `k`.
    pub fn posture(&self, k: usize) -> &[f64] {
        &self.postures[k * self.joints..(k + 1) * self.joints]
    }
    /// Where the end effector was after step `k` (the world's truth).
    pub fn position(&self, k: usize) -> DVec3 {
        self.positions[k]
    }
    /// What the eyes saw after step `k` (`None`: not seen).
    pub fn seen(&self, k: usize) -> Option<[f64; 4]> {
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
    /// Where the end effector ends (the world's truth).
    pub fn final_position(&self) -> DVec3 {
        self.positions[self.kept]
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

    fn start(&mut self, target: DVec3, joints: usize) {
        self.target = target;
        self.joints = joints;
        self.stop = Stop::Done;
        self.postures.clear();
        self.positions.clear();
        self.seen.clear();
        self.kept = 0;
        self.stopped_at = None;
    }

    fn push<A: Body + ?Sized, E: Eyes + ?Sized>(&mut self, arm: &A, eyes: &E, k: usize) {
        let x = arm.end_effector(self.posture(k));
        self.positions.push(x);
        self.seen.push(eyes.see(x));
    }

    fn stop_at(&mut self, k: usize, kept: usize, stop: Stop) {
        self.stopped_at = Some(k);
        self.kept = kept;
        self.stop = stop;
    }
}

/// `|x - y|` in the retina.
#[inline]
fn distance(x: &[f64; 4], y: &[f64; 4]) -> f64 {
    sub4(x, y).iter().map(|d| d * d).sum::<f64>().sqrt()
}

impl<T: Topology> Network<T> {
    /// Reaches `target` with learning off, with up to `corrections.max` visual corrections after
    /// the gross move, each `theta_k = theta_{k-1} + A_s (u - v_{k-1})` clamped into the joint
    /// limits (the first is eq. (1)'s fine move; under the old rule it starts from `w_s`, as its
    /// fine move does). `out` holds every step; with [`Corrections::PAPER`] its final posture is
    /// [`Network::reach`]'s, to the bit.
    ///
    /// # Errors
    /// [`Skip::TargetUnseen`] when the eyes cannot see the target (the arm does not move). Every
    /// other outcome is a reach: an end effector unseen after a move is [`Stop::Unseen`].
    ///
    /// # Panics
    /// If the body's joint count differs from the network's.
    pub fn reach_corrected<A: Body + ?Sized, E: Eyes + ?Sized>(
        &self,
        arm: &A,
        eyes: &E,
        target: DVec3,
        corrections: &Corrections,
        out: &mut Reaching,
    ) -> Result<(), Skip> {
        let n = self.joints;
        assert_eq!(
            arm.joint_count(),
            n,
            "the arm's joint count differs from the network's"
        );
        let eyes = &Whitened::new(eyes, self.whitening.as_ref());
        out.start(target, n);
        out.u = eyes.see(target).ok_or(Skip::TargetUnseen)?;
        let s = self.winner(&out.u);
        out.winner = s;
        let limits = arm.joint_limits();
        out.postures.extend_from_slice(self.theta(s));
        clamp_into(&mut out.postures[..n], limits);
        out.push(arm, eyes, 0);
        let a_s = self.a(s);
        // The observed error after the last step kept (computed once per step).
        let mut last_error = out.seen[0].map(|v| distance(&out.u, &v));
        for k in 1..=corrections.max {
            let (Some(v), Some(error)) = (out.seen[k - 1], last_error) else {
                out.stop_at(k - 1, k - 1, Stop::Unseen);
                return Ok(());
            };
            if corrections.tolerance.is_some_and(|tol| error <= tol) {
                out.stop_at(k - 1, k - 1, Stop::Tolerance);
                return Ok(());
            }
            let from = match (k, self.params.rule) {
                (1, Rule::Old) => self.w[s],
                _ => v,
            };
            out.step.resize(n, 0.0);
            equations::fine_move(a_s, &out.u, &from, &mut out.step);
            out.postures.extend_from_within((k - 1) * n..k * n);
            let theta = &mut out.postures[k * n..];
            for (t, d) in theta.iter_mut().zip(&out.step) {
                *t += d;
            }
            clamp_into(theta, limits);
            out.push(arm, eyes, k);
            let error_k = out.seen[k].map(|v_k| distance(&out.u, &v_k));
            let worse = match error_k {
                None => Some(Stop::Unseen),
                Some(e) => (e >= error).then_some(Stop::NoProgress),
            };
            match worse {
                Some(stop) if corrections.undo_when_worse => {
                    out.stop_at(k, k - 1, stop);
                    return Ok(());
                }
                _ => out.kept = k,
            }
            last_error = error_k;
        }
        Ok(())
    }
}
