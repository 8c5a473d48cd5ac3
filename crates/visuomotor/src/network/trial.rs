//! One trial, move by move: the learner proposes a posture, the world answers with what the
//! cameras saw, and so on until the trial learns ([`Network::begin_trial`], [`Network::tell`]);
//! [`Network::learn`] drives the same steps through a [`World`]. The learning step itself,
//! eqs. (3)-(6) and the Kohonen step, is [`Network::update`].

use world::{Call, Image, World, WorldError, clamp_into, observe_move};

use super::{
    Network, Phase, Skip, TrialRecord, add_normals, executed, fused, limits_of, remedy_rng,
};
use crate::equations::{self, sub4};
use crate::params::{ActiveRemedies, Rule};
use crate::topology::Topology;

/// What a trial asks for next.
#[derive(Debug, PartialEq)]
pub enum Next<'r> {
    /// Put the arm at `posture` and tell what the cameras see of the end effector.
    Move {
        /// The posture, within the joint limits.
        posture: &'r [f64],
        /// Which move of the trial it is.
        call: Call,
    },
    /// The trial is over: it learnt, or was skipped (nothing learnt, counted).
    Done(Result<(), Skip>),
}

/// What a trial asks for next, without the posture (which the record holds).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Step {
    Move(Call),
    Done(Result<(), Skip>),
}

impl Step {
    fn with<'r>(self, rec: &'r TrialRecord) -> Next<'r> {
        match self {
            Step::Done(outcome) => Next::Done(outcome),
            Step::Move(call) => Next::Move {
                posture: match call {
                    Call::Gross => &rec.theta_gross,
                    Call::Fine => &rec.theta_fine,
                    _ => &rec.theta_probe,
                },
                call,
            },
        }
    }
}

/// [`Network::tell`] without a move asked for: no trial is under way.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("no move was asked for: begin a trial first")]
pub struct OutOfTurn;

impl<T: Topology> Network<T> {
    /// One learning trial (`docs/method.md`, "The trial") in `world` for the target the cameras
    /// see at `u` (world units; `None`: unseen, the trial is skipped): the gross and the fine
    /// move (eq. 1) through `world`, then eq. (3), eq. (4), eq. (5), eq. (6) and the Kohonen step
    /// `w_r += eps h_rs (u - w_r)` (`Network::update`).
    ///
    /// `rec` is filled as far as the trial got (its buffers are reused: no allocation once warm).
    /// A skipped trial advances the trial counter and leaves the neurons untouched.
    ///
    /// With [`crate::LearningParams::remedies`] in force on this trial, the fine move is the
    /// remedied one (trust region, exploration noise, probe; see [`crate::Remedies`]) and eq. (3)
    /// is written for the executed move ([`equations::jacobian_update_executed`]); with none in
    /// force the trial is the paper's, to the bit.
    ///
    /// # Joint limits
    /// When the world has [`World::joint_limits`], no posture outside them is ever executed, by
    /// one rule (the paper's arm has none, and the paper says nothing of them):
    /// - every executed posture is clamped into the limits, angle by angle: the gross move
    ///   `clamp(theta_s)`, the fine move `clamp(theta_gross + dtheta)` (and a probe likewise);
    /// - when a clamp cut the fine move (`rec.clamped`), eq. (3) is written for the move the arm
    ///   executed, `dtheta = theta_fine - theta_gross`:
    ///   `A* = A_s + (dtheta - A_s dv) dv^T / |dv|^2` ([`equations::jacobian_update_executed`]
    ///   with step 1 and no damping), so that `A* dv` is the executed move;
    /// - eq. (5)'s `theta*` is clamped into the limits, so eq. (6), a convex step toward it,
    ///   keeps every `theta_r` that starts within them within them.
    ///
    /// # Errors
    /// When the world fails or answers a non-finite image: the trial is abandoned and the map
    /// and its counters are as they were before it.
    ///
    /// # Panics
    /// If the world's joint count differs from the network's.
    pub fn learn<W: World + ?Sized>(
        &mut self,
        world: &mut W,
        u: Option<Image>,
        rec: &mut TrialRecord,
    ) -> Result<Result<(), Skip>, WorldError> {
        let step = self.begin(world.joint_count(), world.joint_limits(), u, rec);
        self.drive(world, step, rec)
    }

    fn drive<W: World + ?Sized>(
        &mut self,
        world: &mut W,
        mut step: Step,
        rec: &mut TrialRecord,
    ) -> Result<Result<(), Skip>, WorldError> {
        loop {
            let call = match step {
                Step::Done(outcome) => return Ok(outcome),
                Step::Move(call) => call,
            };
            let Next::Move { posture, .. } = step.with(rec) else {
                unreachable!("a move")
            };
            let seen = match observe_move(world, posture, rec.trial, call) {
                Ok(seen) => seen,
                Err(e) => {
                    rec.phase = Phase::Idle;
                    return Err(e);
                }
            };
            step = self.tell_step(seen, rec).expect("a move was asked for");
        }
    }

    /// Begins a learning trial for the target the cameras see at `u` (world units; `None`:
    /// unseen), in a world of `limits` (`None`: no joint limits): the first move to make, or the
    /// trial's end. Then answer every [`Next::Move`] with [`Network::tell`]. This is
    /// [`Network::learn`] for a caller who owns the loop (ask and tell); the two give the same
    /// map to the bit. One trial at a time: beginning another abandons the one under way.
    ///
    /// # Panics
    /// If `limits` does not have one pair per joint.
    pub fn begin_trial<'r>(
        &mut self,
        u: Option<Image>,
        limits: Option<&[[f64; 2]]>,
        rec: &'r mut TrialRecord,
    ) -> Next<'r> {
        self.begin(self.joints, limits, u, rec).with(rec)
    }

    fn begin(
        &mut self,
        joints: usize,
        limits: Option<&[[f64; 2]]>,
        u: Option<Image>,
        rec: &mut TrialRecord,
    ) -> Step {
        assert_eq!(
            joints, self.joints,
            "the world's joint count differs from the network's"
        );
        rec.limits.clear();
        if let Some(limits) = limits {
            assert_eq!(limits.len(), self.joints, "one [lo, hi] pair per joint");
            rec.limits.extend_from_slice(limits);
        }
        rec.trial = self.stats.trials;
        rec.a_update_skipped = false;
        rec.probed = false;
        rec.v_probe = None;
        rec.clamped = false;
        self.scratch.active = (self.params.remedies.as_ref()).and_then(|r| r.at(self.stats.trials));
        let Some(u) = u else {
            return self.done(rec, Err(Skip::TargetUnseen));
        };
        // The gross move: the winner `s` and its posture `theta_s`.
        rec.u = self.as_seen(&u);
        rec.winner = self.winner(&rec.u);
        rec.theta_gross.clear();
        rec.theta_gross.extend_from_slice(self.theta(rec.winner));
        clamp_into(&mut rec.theta_gross, limits_of(&rec.limits));
        rec.phase = Phase::Gross;
        Step::Move(Call::Gross)
    }

    /// Tells the trial under way what the cameras saw of the end effector after the move it
    /// asked for (world units; `None`: not seen): the next move to make, or the trial's end.
    ///
    /// # Errors
    /// [`OutOfTurn`] when no move was asked for.
    pub fn tell<'r>(
        &mut self,
        seen: Option<Image>,
        rec: &'r mut TrialRecord,
    ) -> Result<Next<'r>, OutOfTurn> {
        Ok(self.tell_step(seen, rec)?.with(rec))
    }

    fn tell_step(&mut self, seen: Option<Image>, rec: &mut TrialRecord) -> Result<Step, OutOfTurn> {
        Ok(match rec.phase {
            Phase::Idle => return Err(OutOfTurn),
            Phase::Gross => {
                let Some(v_i) = seen else {
                    // No fine move without `v_i`: the arm stays at the gross posture.
                    rec.theta_fine.clone_from(&rec.theta_gross);
                    return Ok(self.done(rec, Err(Skip::GrossUnseen)));
                };
                rec.v_i = self.as_seen(&v_i);
                match self.scratch.active {
                    None => self.fine_move(rec),
                    Some(act) => self.fine_move_remedied(rec, &act),
                }
                rec.phase = Phase::Fine;
                Step::Move(Call::Fine)
            }
            Phase::Fine => {
                let Some(v_f) = seen else {
                    return Ok(self.done(rec, Err(Skip::FineUnseen)));
                };
                rec.v_f = self.as_seen(&v_f);
                match self.scratch.active.and_then(|act| act.probe) {
                    None => self.done(rec, Ok(())),
                    Some(sigma) => {
                        self.probe_move(rec, sigma);
                        rec.phase = Phase::Probe;
                        Step::Move(Call::Probe)
                    }
                }
            }
            Phase::Probe => {
                rec.v_probe = seen.map(|v| self.as_seen(&v));
                self.done(rec, Ok(()))
            }
        })
    }

    /// Ends the trial: counts it and, when it was not skipped, learns.
    fn done(&mut self, rec: &mut TrialRecord, outcome: Result<(), Skip>) -> Step {
        rec.phase = Phase::Idle;
        self.stats.trials += 1;
        if rec.probed {
            self.stats.probe_moves += 1;
            if rec.v_probe.is_none() {
                self.stats.unseen_probe += 1;
            }
        }
        match outcome {
            Err(skip) => self.stats.count(skip),
            Ok(()) => self.update(rec),
        }
        Step::Done(outcome)
    }

    /// The fine move after a seen gross move, eq. (1): `theta_s + A_s (u - v_i)` (the old rule:
    /// `A_s (u - w_s)`), clamped into the limits.
    fn fine_move(&self, rec: &mut TrialRecord) {
        let s = rec.winner;
        let from = match self.params.rule {
            Rule::New => rec.v_i,
            Rule::Old => self.w[s],
        };
        rec.theta_fine.resize(self.joints, 0.0);
        equations::fine_move(self.a(s), &rec.u, &from, &mut rec.theta_fine);
        for (t, g) in rec.theta_fine.iter_mut().zip(&rec.theta_gross) {
            *t += g;
        }
        rec.clamped = clamp_into(&mut rec.theta_fine, limits_of(&rec.limits));
    }

    /// The fine move of a trial with remedies in force (`act`), after a seen gross move: eq. (1)'s
    /// `dtheta`, scaled into the trust region ([`equations::trust_region`]), plus exploration
    /// noise. The executed move is kept in the scratch for eq. (3), the noise stream for a probe.
    fn fine_move_remedied(&mut self, rec: &mut TrialRecord, act: &ActiveRemedies) {
        let s = rec.winner;
        let from = match self.params.rule {
            Rule::New => rec.v_i,
            Rule::Old => self.w[s],
        };
        let m = 4 * self.joints;
        let a_s = &self.a[s * m..(s + 1) * m];
        let sc = &mut self.scratch;
        let mut rng = remedy_rng(act.seed, rec.trial);
        equations::fine_move(a_s, &rec.u, &from, &mut sc.dtheta);
        if let Some(max) = act.max_fine_move {
            equations::trust_region(&mut sc.dtheta, max);
        }
        if let Some(sigma) = act.explore {
            add_normals(&mut rng, sigma, &mut sc.dtheta);
        }
        rec.theta_fine.clear();
        rec.theta_fine
            .extend(sc.dtheta.iter().zip(&rec.theta_gross).map(|(d, g)| d + g));
        if clamp_into(&mut rec.theta_fine, limits_of(&rec.limits)) {
            rec.clamped = true;
            executed(&mut sc.dtheta, &rec.theta_fine, &rec.theta_gross);
        }
        sc.rng = act.probe.is_some().then_some(rng);
    }

    /// The learning-only probe after a seen fine move: `A_s (u - v_f) + xi`, `xi ~ N(0,
    /// sigma^2)` per joint from the trial's noise stream (after the exploration noise).
    fn probe_move(&mut self, rec: &mut TrialRecord, sigma: f64) {
        let m = 4 * self.joints;
        let a_s = &self.a[rec.winner * m..(rec.winner + 1) * m];
        let sc = &mut self.scratch;
        rec.probed = true;
        equations::fine_move(a_s, &rec.u, &rec.v_f, &mut sc.dtheta_probe);
        if sigma > 0.0 {
            let rng = sc.rng.as_mut().expect("kept by the remedied fine move");
            add_normals(rng, sigma, &mut sc.dtheta_probe);
        }
        rec.theta_probe.clear();
        rec.theta_probe.extend(
            sc.dtheta_probe
                .iter()
                .zip(&rec.theta_fine)
                .map(|(d, f)| d + f),
        );
        if clamp_into(&mut rec.theta_probe, limits_of(&rec.limits)) {
            rec.clamped = true;
            executed(&mut sc.dtheta_probe, &rec.theta_probe, &rec.theta_fine);
        }
    }

    /// The learning step of a trial whose moves were all seen: eq. (3) (`A*`), eq. (4) for the
    /// winner, eq. (5) (`theta*`), then eq. (4) (when shared), eq. (6) and the Kohonen step over
    /// the lattice in one fused pass; in an adaptation episode ([`crate::Adapt`]), with its
    /// rates, the winner's corrections spread instead.
    fn update(&mut self, rec: &mut TrialRecord) {
        let episode = self.adapt_step(rec);
        let rates = episode.unwrap_or_else(|| self.params.rates(rec.trial));
        let (_, sigma, eps_out, sigma_out) = rates;
        let s = rec.winner;
        // On a lattice `h'` is computed in the pass below, only where it can change a bit;
        // `h'_ss` is exactly 1 there (a product of factors `exp(0) = 1`).
        let boxed = self.topology.lattice().is_some();
        let h_out_s = if boxed {
            1.0
        } else {
            let sc = &mut self.scratch;
            self.topology.neighbourhood(s, sigma_out, &mut sc.h_out);
            self.topology.neighbourhood(s, sigma, &mut sc.h);
            sc.h_out[s]
        };
        let has_a_star = self.jacobian_star(rec);
        self.winner_jacobian(rec, has_a_star, eps_out * h_out_s, eps_out);
        let has_theta_star = self.posture_star(rec);
        if episode.is_some() {
            let a_star = std::mem::take(&mut self.scratch.a_star);
            let theta_star = std::mem::take(&mut self.scratch.theta_star);
            self.spread_corrections(
                rec,
                has_a_star.then_some(&a_star[..]),
                has_theta_star.then_some(&theta_star[..]),
                rates,
            );
            self.scratch.a_star = a_star;
            self.scratch.theta_star = theta_star;
        } else {
            self.share(rec, has_a_star, has_theta_star, rates);
        }
        debug_assert!(self.is_finite(), "a non-finite number entered the network");
    }

    /// Eq. (3): `A*`, the winner's improved Jacobian estimate, into the scratch; with remedies,
    /// for the executed move (the probe's, when it probed). Whether there is one.
    fn jacobian_star(&mut self, rec: &TrialRecord) -> bool {
        let (s, m) = (rec.winner, 4 * self.joints);
        let p = &self.params;
        let sc = &mut self.scratch;
        let dv = sub4(&rec.v_f, &rec.v_i);
        let a_s = &self.a[s * m..(s + 1) * m];
        match &sc.active {
            None if rec.clamped => {
                executed(&mut sc.dtheta, &rec.theta_fine, &rec.theta_gross);
                equations::jacobian_update_executed(
                    a_s,
                    &sc.dtheta,
                    &dv,
                    1.0,
                    0.0,
                    p.dv_min,
                    &mut sc.a_star,
                )
            }
            None => {
                let residual =
                    equations::jacobian_residual(p.rule, &rec.u, &rec.v_f, &self.w[s], &dv);
                equations::jacobian_update(a_s, &residual, &dv, p.dv_min, &mut sc.a_star)
            }
            Some(act) => {
                let (moved_by, seen) = match (rec.probed, rec.v_probe) {
                    (false, _) => (&sc.dtheta, Some(dv)),
                    (true, v_p) => (&sc.dtheta_probe, v_p.map(|v_p| sub4(&v_p, &rec.v_f))),
                };
                seen.is_some_and(|dv| {
                    equations::jacobian_update_executed(
                        a_s,
                        moved_by,
                        &dv,
                        act.step,
                        act.damping,
                        p.dv_min,
                        &mut sc.a_star,
                    )
                })
            }
        }
    }

    /// Eq. (4) for the winner (`shared` its rate with sharing, `alone` without): the new `A_s`
    /// that eq. (5) needs, into the scratch. With sharing, the pass applies eq. (4) to every
    /// neuron, the winner by this same expression; without, the winner's `A_s` is written here.
    fn winner_jacobian(
        &mut self,
        rec: &mut TrialRecord,
        has_a_star: bool,
        shared: f64,
        alone: f64,
    ) {
        let m = 4 * self.joints;
        let share_a = self.params.share_a;
        let a_s = &mut self.a[rec.winner * m..(rec.winner + 1) * m];
        let sc = &mut self.scratch;
        sc.a_new.copy_from_slice(a_s);
        if has_a_star {
            let g = if share_a { shared } else { alone };
            equations::step_toward(&mut sc.a_new, &sc.a_star, g);
            if !share_a {
                a_s.copy_from_slice(&sc.a_new);
                sc.boxes.floor_out.lower(&sc.a_new);
            }
        } else {
            rec.a_update_skipped = true;
            self.stats.a_updates_skipped += 1;
        }
    }

    /// Eq. (5): `theta*` with the new `A_s`, clamped into the joint limits, into the scratch.
    /// Whether it is finite.
    fn posture_star(&mut self, rec: &TrialRecord) -> bool {
        let (s, n) = (rec.winner, self.joints);
        let p = &self.params;
        let e = equations::posture_error(p.rule, p.eq5, &rec.u, &rec.v_i, &rec.v_f, &self.w[s]);
        let sc = &mut self.scratch;
        let theta_s = &self.theta[s * n..(s + 1) * n];
        let has = equations::posture_target(theta_s, &sc.a_new, &e, &mut sc.theta_star);
        clamp_into(&mut sc.theta_star, limits_of(&rec.limits));
        if !has {
            self.stats.theta_updates_skipped += 1;
        }
        has
    }

    /// Eq. (4) (when shared) and eq. (6) for every neuron, and the Kohonen step:
    /// `equations::step_toward` and `equations::kohonen_move` on each neuron that can change. On
    /// a lattice, only the boxes where a bit can change; else (or without a box proof) one pass
    /// over every neuron.
    fn share(
        &mut self,
        rec: &TrialRecord,
        has_a_star: bool,
        has_theta_star: bool,
        (eps, sigma, eps_out, sigma_out): (f64, f64, f64, f64),
    ) {
        let (s, n) = (rec.winner, self.joints);
        let p = &self.params;
        let sc = &mut self.scratch;
        let boxed = self.topology.lattice().is_some();
        let mut pass = fused::Pass {
            a_star: (has_a_star && p.share_a).then_some(&sc.a_star[..]),
            theta_star: has_theta_star.then_some(&sc.theta_star[..]),
            eps_out,
            h_out: &[],
            eps,
            h: &[],
            u: &rec.u,
            cut_out: p.neighbourhood.cutoff(),
            cut: p.neighbourhood.cutoff(),
        };
        let done = match self.topology.lattice() {
            Some(lattice) if boxed => fused::BoxPass {
                pass: fused::Pass { ..pass },
                lattice,
                winner: s,
                sigma,
                sigma_out,
                trial: rec.trial,
            }
            .run(
                &mut sc.boxes,
                &mut sc.winners,
                n,
                (&mut self.a, &mut self.theta, &mut self.w),
            ),
            _ => false,
        };
        if !done {
            if boxed {
                self.topology.neighbourhood(s, sigma_out, &mut sc.h_out);
                self.topology.neighbourhood(s, sigma, &mut sc.h);
            }
            pass.h_out = &sc.h_out;
            pass.h = &sc.h;
            pass.run(n, &mut self.a, &mut self.theta, &mut self.w);
            sc.winners.refill(&self.w);
        }
    }
}

impl<T: Topology> world::Learner for Network<T> {
    fn joint_count(&self) -> usize {
        self.joints
    }

    /// A training target from `world`, then [`Network::learn`]; the moves it made (2, or 3
    /// with a probe; fewer when the cameras lost sight).
    fn learn_in<W: World>(&mut self, world: &mut W) -> Result<u32, WorldError> {
        let u = world::observe_target(world, world::Target::Training, self.stats.trials)?;
        let mut rec = std::mem::take(&mut self.scratch.rec);
        let outcome = self.learn(world, u, &mut rec);
        let moves = match outcome {
            Ok(Ok(())) => 2 + u32::from(rec.probed),
            Ok(Err(Skip::TargetUnseen)) | Err(_) => 0,
            Ok(Err(Skip::GrossUnseen)) => 1,
            Ok(Err(Skip::FineUnseen)) => 2,
        };
        self.scratch.rec = rec;
        outcome.map(|_| moves)
    }

    fn reach_in<W: World>(
        &self,
        world: &mut W,
        target: Image,
        corrections: &world::Corrections,
        out: &mut world::ReachTrace,
    ) -> Result<(), WorldError> {
        self.reach_corrected(world, &target, corrections, out)
    }
}
