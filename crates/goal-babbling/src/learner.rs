//! The learner: goal sequences, one arm movement per [`Learner::step`], the weighted update, and
//! the reach with and without visual feedback.

use rand::{Rng, RngExt};
use world::{Body, Eyes, WorkSpace};

use crate::llm::{LocalLinearMap, Scratch};
use crate::noise::ExplorationNoise;
use crate::weights::Weight;
use crate::{GoalBabblingError, GoalBabblingParams, PrototypeSite};

/// How many targets may be drawn in a row that the eyes cannot see before [`Learner::step`] gives
/// up with [`GoalBabblingError::NoVisibleTarget`].
pub const MAX_TARGET_DRAWS: usize = 1000;

/// What one arm movement of babbling was for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MoveKind {
    /// A movement toward a goal `x*_t` on a line between two targets.
    Goal,
    /// A movement of a return to the home posture `q^home` (no goal).
    Home,
}

/// What one [`Learner::step`] did: one arm movement and what was learned from it.
#[derive(Clone, Debug, PartialEq)]
pub struct StepRecord {
    /// What the movement was for.
    pub kind: MoveKind,
    /// The goal `x*_t` (retina), for a [`MoveKind::Goal`] movement.
    pub goal: Option<[f64; 4]>,
    /// The executed posture `q_t` (estimate plus exploration noise, or a posture on the way home).
    pub posture: Vec<f64>,
    /// Where the eyes saw the end effector, `x_t`, or `None` if they could not.
    pub seen: Option<[f64; 4]>,
    /// The example's weight, or `None` when nothing was learned (this or the previous outcome
    /// unseen, or a non-finite step refused).
    pub weight: Option<Weight>,
    /// `|q_t - g(x_t)|` before the update, when something was learned.
    pub error: Option<f64>,
    /// Whether a prototype was inserted (at the goal before the movement, or at the outcome
    /// before learning, as [`GoalBabblingParams::prototype_site`] says).
    pub inserted: bool,
}

/// Counters of a learner's arm movements and of what came of them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Every arm movement of babbling: `goal_movements + home_movements`. Reaches
    /// ([`Learner::reach_corrected`]) are not counted here: each [`Reach`] says how many movements it
    /// made.
    pub movements: u64,
    /// Movements toward a goal.
    pub goal_movements: u64,
    /// Movements of returns home.
    pub home_movements: u64,
    /// Movements whose example was learned.
    pub learned: u64,
    /// Movements whose outcome the eyes could not see.
    pub unseen: u64,
    /// Examples refused because the update would not have been finite.
    pub refused: u64,
    /// Lines of goals begun.
    pub lines: u64,
    /// Returns home begun.
    pub home_returns: u64,
    /// Prototypes inserted (the map has one more: the initial one).
    pub inserted: u64,
    /// Targets drawn that the eyes could not see (drawn again).
    pub unseen_targets: u64,
}

/// One reach with the learned estimate, optionally followed by one visual-feedback fine move.
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    /// `theta_g = g(x*)`.
    pub gross: Vec<f64>,
    /// Where the eyes saw the end effector after the gross move.
    pub gross_seen: Option<[f64; 4]>,
    /// `theta_f = theta_g + J_g (x* - x_observed)`, when the gross move was seen.
    pub fine: Option<Vec<f64>>,
    /// Arm movements made: 1, or 2 with the fine move.
    pub movements: u32,
}

impl Reach {
    /// The posture the arm ended in: the fine move's if there was one, else the gross move's.
    pub fn final_posture(&self) -> &[f64] {
        self.fine.as_deref().unwrap_or(&self.gross)
    }
}

/// A reach with iterated corrections ([`Learner::reach_iterated`]): every step's posture and
/// what the eyes saw after it, and the step the arm ends in.
#[derive(Clone, Debug, PartialEq)]
pub struct IteratedReach {
    /// Step 0 the gross move `g(x*)`, step `k` the `k`-th correction.
    pub postures: Vec<Vec<f64>>,
    /// What the eyes saw after each step (`None`: not seen).
    pub seen: Vec<Option<[f64; 4]>>,
    /// The step the arm ends in.
    pub kept: usize,
    /// The step after which the reach decided to stop early (`None`: it made every correction).
    pub stopped_at: Option<usize>,
}

impl IteratedReach {
    /// The step the same reach ends in when allowed at most `max` corrections (the corrections
    /// do not depend on how many are allowed).
    pub fn kept_within(&self, max: usize) -> usize {
        match self.stopped_at {
            Some(at) if at <= max => self.kept,
            _ => max.min(self.kept),
        }
    }
}

/// Where the goal sequence is.
#[derive(Clone, Debug, PartialEq)]
enum Phase {
    /// A new line begins at `start` with the next movement.
    NewLine { start: [f64; 4] },
    /// On the line from `from` to `to`; the next goal is number `next` of `steps_per_line`.
    Line {
        from: [f64; 4],
        to: [f64; 4],
        next: usize,
    },
    /// Returning home from `from`; the next posture is number `next` of `home_steps`.
    Home { from: Vec<f64>, next: usize },
}

/// The movement before the current one: what the weights compare with.
#[derive(Clone, Debug, PartialEq)]
struct Previous {
    goal: [f64; 4],
    seen: Option<[f64; 4]>,
    posture: Vec<f64>,
}

/// Online Goal Babbling on a [`Body`] seen by [`Eyes`]: the inverse estimate, the exploration
/// noise, the goal sequence and the counters.
///
/// Driven from outside one arm movement at a time ([`Learner::step`]) or many
/// ([`Learner::babble`]); the arm and eyes are passed to every call, so a tool pickup or a camera
/// drift is simply a different `arm` or `eyes` from some movement on.
#[derive(Clone, Debug, PartialEq)]
pub struct Learner {
    params: GoalBabblingParams,
    map: LocalLinearMap,
    noise: ExplorationNoise,
    phase: Phase,
    previous: Previous,
    /// Where the eyes last saw the end effector at `q^home`.
    home_seen: [f64; 4],
    stats: Stats,
    buffers: Buffers,
}

/// The movement loop's reusable buffers: nothing of the learner's state (they are refilled
/// before every use), so every two learners' buffers compare equal.
#[derive(Clone, Debug, Default)]
struct Buffers {
    /// The map's buffers at the point being learned (or inserted at).
    map: Scratch,
    /// `q_t - q_{t-1}`.
    joint_step: Vec<f64>,
}

impl PartialEq for Buffers {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

fn sub4(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

fn lerp4(a: &[f64; 4], b: &[f64; 4], t: f64) -> [f64; 4] {
    std::array::from_fn(|j| a[j] + t * (b[j] - a[j]))
}

impl Learner {
    /// A fresh learner: the estimate is the constant `g(x*) = q^home` with one prototype where the
    /// eyes see the end effector at `q^home` (the arm starts there; looking is not a movement),
    /// and the exploration noise's `A_0`, `b_0` are drawn from `rng`.
    ///
    /// # Errors
    /// Invalid `params` ([`GoalBabblingParams::validate`]); an arm whose joint count is not
    /// `q_home`'s ([`GoalBabblingError::JointCount`]); a home posture the eyes cannot see
    /// ([`GoalBabblingError::HomeUnseen`]).
    pub fn new<A: Body, E: Eyes, R: Rng + ?Sized>(
        params: GoalBabblingParams,
        arm: &A,
        eyes: &E,
        rng: &mut R,
    ) -> Result<Self, GoalBabblingError> {
        params.validate()?;
        check_joints(&params, arm)?;
        let home_seen = eyes
            .see(arm.end_effector(&params.q_home))
            .ok_or(GoalBabblingError::HomeUnseen)?;
        let n = params.joint_count();
        let map = LocalLinearMap::constant(home_seen, &params.q_home, params.radius)
            .with_weight_cutoff(params.weight_cutoff);
        let noise = ExplorationNoise::new(n, params.sigma, params.sigma_delta, rng);
        Ok(Self {
            previous: Previous {
                goal: home_seen,
                seen: Some(home_seen),
                posture: params.q_home.clone(),
            },
            phase: Phase::NewLine { start: home_seen },
            home_seen,
            map,
            noise,
            params,
            stats: Stats::default(),
            buffers: Buffers::default(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &GoalBabblingParams {
        &self.params
    }

    /// The inverse estimate `g`.
    pub fn map(&self) -> &LocalLinearMap {
        &self.map
    }

    /// The exploration noise `E_t` as it is now.
    pub fn noise(&self) -> &ExplorationNoise {
        &self.noise
    }

    /// The counters.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Where the eyes last saw the end effector at `q^home` (at construction, then at the end of
    /// every return home).
    pub fn home_seen(&self) -> [f64; 4] {
        self.home_seen
    }

    /// The posture the estimate suggests for a goal the eyes see at `goal`: `g(goal)`. Uses only
    /// the estimate; no noise, no movement, no learning.
    pub fn reach(&self, goal: [f64; 4]) -> Vec<f64> {
        self.map.output(&goal)
    }

    /// The visual-feedback fine move after a gross move to `gross` that the eyes saw at `seen`:
    /// `theta_f = gross + J_g (goal - seen)`, with `J_g = sum_k psi_k(goal) M_k` the estimate's own
    /// `d theta / d x*` at the goal ([`LocalLinearMap::weighted_slope`]).
    ///
    /// # Panics
    /// If `gross` does not have one angle per joint.
    pub fn fine_move(&self, goal: [f64; 4], gross: &[f64], seen: [f64; 4]) -> Vec<f64> {
        assert_eq!(
            gross.len(),
            self.map.joint_count(),
            "gross must have one angle per joint"
        );
        fine_with(&self.map.weighted_slope(&goal), goal, gross, seen)
    }

    /// Reaches for a goal the eyes see at `goal`: the gross move `g(goal)` (one arm movement), and
    /// with `correct` one fine move ([`Learner::fine_move`]) if the eyes saw the gross move (a
    /// second movement). Learns nothing and counts nothing in [`Stats`].
    ///
    /// # Errors
    /// [`GoalBabblingError::JointCount`] if `arm` does not have the learner's joint count.
    pub fn reach_corrected<A: Body, E: Eyes>(
        &self,
        arm: &A,
        eyes: &E,
        goal: [f64; 4],
        correct: bool,
    ) -> Result<Reach, GoalBabblingError> {
        check_joints(&self.params, arm)?;
        // The fine move's Jacobian is the slope at the goal: the same weights as the gross move's.
        let (gross, slope) = if correct {
            let (gross, slope) = self.map.output_and_slope(&goal);
            (gross, Some(slope))
        } else {
            (self.reach(goal), None)
        };
        let gross_seen = eyes.see(arm.end_effector(&gross));
        let fine = match (slope, gross_seen) {
            (Some(slope), Some(seen)) => Some(fine_with(&slope, goal, &gross, seen)),
            _ => None,
        };
        let movements = if fine.is_some() { 2 } else { 1 };
        Ok(Reach {
            gross,
            gross_seen,
            fine,
            movements,
        })
    }

    /// Reaches for a goal the eyes see at `goal` with up to `corrections` visual corrections
    /// through the map's own slope at the goal, `theta_k = theta_{k-1} + J_g (goal - seen_{k-1})`
    /// (the first is [`Learner::reach_corrected`]'s fine move); a correction that does not bring
    /// what the eyes see closer to the goal (or loses sight) is undone and ends the reach, as the
    /// SOM controller's do. Learns nothing and counts nothing.
    ///
    /// # Errors
    /// [`GoalBabblingError::JointCount`] if `arm` does not have the learner's joint count.
    pub fn reach_iterated<A: Body, E: Eyes>(
        &self,
        arm: &A,
        eyes: &E,
        goal: [f64; 4],
        corrections: usize,
    ) -> Result<IteratedReach, GoalBabblingError> {
        check_joints(&self.params, arm)?;
        let (gross, slope) = self.map.output_and_slope(&goal);
        let mut out = IteratedReach {
            seen: vec![eyes.see(arm.end_effector(&gross))],
            postures: vec![gross],
            kept: 0,
            stopped_at: None,
        };
        let distance = |v: &[f64; 4]| sub4(&goal, v).iter().map(|d| d * d).sum::<f64>().sqrt();
        for k in 1..=corrections {
            let Some(seen) = out.seen[k - 1] else {
                out.stopped_at = Some(k - 1);
                break;
            };
            let next = fine_with(&slope, goal, &out.postures[k - 1], seen);
            let now = eyes.see(arm.end_effector(&next));
            out.postures.push(next);
            out.seen.push(now);
            if now.is_none_or(|v| distance(&v) >= distance(&seen)) {
                out.stopped_at = Some(k);
                break;
            }
            out.kept = k;
        }
        Ok(out)
    }

    /// Runs `movements` arm movements of babbling ([`Learner::step`]).
    ///
    /// # Errors
    /// As [`Learner::step`]; the movements before the failing one are kept.
    pub fn babble<A: Body, E: Eyes, R: Rng + ?Sized>(
        &mut self,
        arm: &A,
        eyes: &E,
        work_space: &WorkSpace,
        movements: u64,
        rng: &mut R,
    ) -> Result<(), GoalBabblingError> {
        for _ in 0..movements {
            self.step(arm, eyes, work_space, rng)?;
        }
        Ok(())
    }

    /// One arm movement of babbling, and learning from it.
    ///
    /// On a line of goals: the next goal `x*_t` (with [`PrototypeSite::Goal`], a prototype there
    /// if none lies within `d`); `q_t = g(x*_t) + E_t(x*_t)`; the arm moves, the eyes see `x_t`
    /// (with [`PrototypeSite::Outcome`], a prototype there if none lies within `d`); the example
    /// `(x_t, q_t)` is learned with weight `w = w_dir * w_eff` ([`LocalLinearMap::learn`] with
    /// rates `eta * w`, `eta_slope * w`). A new line starts at the last one's target (or where
    /// home was seen) and ends at a target drawn from `work_space` and seen by the eyes. After a
    /// line, with probability `p_home`, the arm returns home along a straight line in joint space
    /// in `home_steps` movements, each learned with `w = w_eff`. The noise
    /// takes one step of its walk after every movement.
    ///
    /// # Errors
    /// [`GoalBabblingError::JointCount`] if `arm` does not have the learner's joint count
    /// (nothing moves); [`GoalBabblingError::NoVisibleTarget`] if [`MAX_TARGET_DRAWS`] targets
    /// in a row were unseen.
    pub fn step<A: Body, E: Eyes, R: Rng + ?Sized>(
        &mut self,
        arm: &A,
        eyes: &E,
        work_space: &WorkSpace,
        rng: &mut R,
    ) -> Result<StepRecord, GoalBabblingError> {
        check_joints(&self.params, arm)?;
        if let Phase::NewLine { start } = self.phase {
            let to = self.draw_target(eyes, work_space, rng)?;
            self.stats.lines += 1;
            self.phase = Phase::Line {
                from: start,
                to,
                next: 1,
            };
        }
        // Every arm below sets the next phase.
        let phase = std::mem::replace(&mut self.phase, Phase::NewLine { start: [0.0; 4] });
        let record = match phase {
            Phase::Line { from, to, next } => {
                let record = self.goal_movement(arm, eyes, lerp4(&from, &to, self.line_t(next)));
                self.phase = if next < self.params.steps_per_line {
                    Phase::Line {
                        from,
                        to,
                        next: next + 1,
                    }
                } else if rng.random::<f64>() < self.params.p_home {
                    self.stats.home_returns += 1;
                    Phase::Home {
                        from: record.posture.clone(),
                        next: 1,
                    }
                } else {
                    Phase::NewLine { start: to }
                };
                record
            }
            Phase::Home { from, next } => {
                let record = self.home_movement(arm, eyes, &from, next);
                self.phase = if next < self.params.home_steps {
                    Phase::Home {
                        from,
                        next: next + 1,
                    }
                } else {
                    // The next line starts where home was seen (or, unseen, where it was last).
                    if let Some(seen) = record.seen {
                        self.home_seen = seen;
                    }
                    Phase::NewLine {
                        start: self.home_seen,
                    }
                };
                record
            }
            Phase::NewLine { .. } => unreachable!("a new line was begun above"),
        };
        self.noise.drift(rng);
        Ok(record)
    }

    fn line_t(&self, next: usize) -> f64 {
        if next == self.params.steps_per_line {
            1.0
        } else {
            next as f64 / self.params.steps_per_line as f64
        }
    }

    fn draw_target<E: Eyes, R: Rng + ?Sized>(
        &mut self,
        eyes: &E,
        work_space: &WorkSpace,
        rng: &mut R,
    ) -> Result<[f64; 4], GoalBabblingError> {
        for _ in 0..MAX_TARGET_DRAWS {
            if let Some(x) = eyes.see(work_space.sample(rng)) {
                return Ok(x);
            }
            self.stats.unseen_targets += 1;
        }
        Err(GoalBabblingError::NoVisibleTarget {
            draws: MAX_TARGET_DRAWS,
        })
    }

    fn goal_movement<A: Body, E: Eyes>(&mut self, arm: &A, eyes: &E, goal: [f64; 4]) -> StepRecord {
        let mut inserted = self.params.prototype_site == PrototypeSite::Goal && {
            self.map.distances_into(&goal, &mut self.buffers.map.d);
            self.insert()
        };
        let mut posture = self.map.output_in(&goal, &mut self.buffers.map);
        self.noise.add_to(&goal, &mut posture);
        let seen = eyes.see(arm.end_effector(&posture));
        self.stats.movements += 1;
        self.stats.goal_movements += 1;
        let weight = match (seen, self.previous.seen) {
            (Some(x), Some(x_prev)) => Some(Weight::goal_directed(
                &sub4(&x, &x_prev),
                &sub4(&goal, &self.previous.goal),
                joint_step(
                    &mut self.buffers.joint_step,
                    &posture,
                    &self.previous.posture,
                ),
                self.params.w_eff_max,
            )),
            _ => None,
        };
        inserted |= self.insert_at_outcome(seen);
        let (weight, error) = self.learn(seen.is_some(), &posture, weight);
        self.previous.goal = goal;
        self.previous.seen = seen;
        self.previous.posture.clone_from(&posture);
        StepRecord {
            kind: MoveKind::Goal,
            goal: Some(goal),
            posture,
            seen,
            weight,
            error,
            inserted,
        }
    }

    fn home_movement<A: Body, E: Eyes>(
        &mut self,
        arm: &A,
        eyes: &E,
        from: &[f64],
        next: usize,
    ) -> StepRecord {
        let home = &self.params.q_home;
        let posture: Vec<f64> = if next == self.params.home_steps {
            home.clone()
        } else {
            let t = next as f64 / self.params.home_steps as f64;
            from.iter()
                .zip(home)
                .map(|(a, b)| a + t * (b - a))
                .collect()
        };
        let seen = eyes.see(arm.end_effector(&posture));
        self.stats.movements += 1;
        self.stats.home_movements += 1;
        let weight = match (seen, self.previous.seen) {
            (Some(x), Some(x_prev)) => Some(Weight::homeward(
                &sub4(&x, &x_prev),
                joint_step(
                    &mut self.buffers.joint_step,
                    &posture,
                    &self.previous.posture,
                ),
                self.params.w_eff_max,
            )),
            _ => None,
        };
        let inserted = self.insert_at_outcome(seen);
        let (weight, error) = self.learn(seen.is_some(), &posture, weight);
        // A return has no goal: the next line's first goal step is compared with where the arm
        // was seen (or, unseen, with the previous goal).
        self.previous.goal = seen.unwrap_or(self.previous.goal);
        self.previous.seen = seen;
        self.previous.posture.clone_from(&posture);
        StepRecord {
            kind: MoveKind::Home,
            goal: None,
            posture,
            seen,
            weight,
            error,
            inserted,
        }
    }

    /// Inserts a prototype at the point of the buffered distances if none lies within `d` and
    /// the map is not full.
    fn insert(&mut self) -> bool {
        let insert = self.map.len() < self.params.max_prototypes
            && self.buffers.map.d.nearest() > self.params.radius;
        if insert {
            self.map.insert_at(&mut self.buffers.map);
            self.stats.inserted += 1;
        }
        insert
    }

    /// Buffers the distances from the outcome, if seen, and with [`PrototypeSite::Outcome`]
    /// inserts a prototype there if needed.
    fn insert_at_outcome(&mut self, seen: Option<[f64; 4]>) -> bool {
        let Some(x) = seen else {
            return false;
        };
        self.map.distances_into(&x, &mut self.buffers.map.d);
        self.params.prototype_site == PrototypeSite::Outcome && self.insert()
    }

    /// Learns `(seen, posture)` with rates `eta * w` and `eta_slope * w` (the seen outcome's
    /// distances buffered by [`Learner::insert_at_outcome`]); counts what happened.
    fn learn(
        &mut self,
        seen: bool,
        posture: &[f64],
        weight: Option<Weight>,
    ) -> (Option<Weight>, Option<f64>) {
        if !seen {
            self.stats.unseen += 1;
            return (None, None);
        }
        let Some(weight) = weight else {
            return (None, None);
        };
        let (eta, eta_slope) = (self.params.eta, self.params.eta_slope);
        match self.map.learn_at(
            &mut self.buffers.map,
            posture,
            eta * weight.w,
            eta_slope * weight.w,
        ) {
            Some(err) => {
                self.stats.learned += 1;
                (Some(weight), Some(err))
            }
            None => {
                self.stats.refused += 1;
                (None, None)
            }
        }
    }
}

/// `gross + J (goal - seen)` for the Jacobian `J` (n x 4 row-major).
fn fine_with(j: &[f64], goal: [f64; 4], gross: &[f64], seen: [f64; 4]) -> Vec<f64> {
    let dx = sub4(&goal, &seen);
    gross
        .iter()
        .zip(j.chunks_exact(4))
        .map(|(g, row)| g + row[0] * dx[0] + row[1] * dx[1] + row[2] * dx[2] + row[3] * dx[3])
        .collect()
}

/// `q - q_prev` into `out`.
fn joint_step<'a>(out: &'a mut Vec<f64>, q: &[f64], q_prev: &[f64]) -> &'a [f64] {
    out.clear();
    out.extend(q.iter().zip(q_prev).map(|(a, b)| a - b));
    out
}

fn check_joints<A: Body>(params: &GoalBabblingParams, arm: &A) -> Result<(), GoalBabblingError> {
    let (want, got) = (params.joint_count(), arm.joint_count());
    if want == got {
        Ok(())
    } else {
        Err(GoalBabblingError::JointCount { want, got })
    }
}
