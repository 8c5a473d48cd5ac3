//! The learner: goal sequences, one arm movement per [`Learner::step`], the weighted update, and
//! the reach with visual corrections through the map's own slope.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use world::{
    Call, Corrections, Image, ReachTrace, Target, World, WorldError, clamp_into, observe_move,
    observe_target,
};

use crate::llm::{LocalLinearMap, Scratch};
use crate::noise::ExplorationNoise;
use crate::weights::Weight;
use crate::{GoalBabblingError, GoalBabblingParams, PrototypeSite};

/// How many targets in a row the world may show unseen before [`Learner::step`] gives up with
/// [`GoalBabblingError::NoVisibleTarget`].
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
    /// ([`Learner::reach_corrected`]) are not counted here.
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
    /// Targets the world showed that the cameras did not see (another was asked for).
    pub unseen_targets: u64,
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

/// Online Goal Babbling in a [`World`]: the inverse estimate, the exploration noise, the goal
/// sequence, its random stream and the counters.
///
/// Driven from outside one arm movement at a time ([`Learner::step`]) or many
/// ([`Learner::babble`]); the world is passed to every call, so a tool pickup or a camera drift
/// is simply a changed world from some movement on. Every image is divided by the world's image
/// scale ([`World::image_scale`]) before the learner sees it: its radius, noise and caps are
/// stated for a scale of 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Learner {
    params: GoalBabblingParams,
    image_scale: f64,
    rng: ChaCha8Rng,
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
    /// A fresh learner: the arm goes to `q^home` (not counted as a movement), the estimate is the
    /// constant `g(x*) = q^home` with one prototype where the cameras see the end effector
    /// there, and the exploration noise's `A_0`, `b_0` are drawn from `rng`, the stream the
    /// learner keeps for its noise and its returns home.
    ///
    /// # Errors
    /// Invalid `params` ([`GoalBabblingParams::validate`]); a world whose joint count is not
    /// `q_home`'s ([`GoalBabblingError::JointCount`]) or that describes itself wrongly
    /// ([`world::check_world`]: [`GoalBabblingError::Invalid`]); `q_home` outside the joint
    /// limits ([`GoalBabblingError::Invalid`]); a home posture the cameras do not see
    /// ([`GoalBabblingError::HomeUnseen`]); a world that fails ([`GoalBabblingError::World`]).
    pub fn new<W: World + ?Sized>(
        params: GoalBabblingParams,
        world: &mut W,
        mut rng: ChaCha8Rng,
    ) -> Result<Self, GoalBabblingError> {
        params.validate()?;
        check_joints(&params, world)?;
        world::check_world(world).map_err(|e| GoalBabblingError::Invalid {
            field: "world".into(),
            expected: "a world that describes itself".into(),
            got: e,
        })?;
        let mut home = params.q_home.clone();
        if clamp_into(&mut home, world.joint_limits()) {
            return Err(GoalBabblingError::Invalid {
                field: "q_home".into(),
                expected: "a posture within the world's joint limits".into(),
                got: format!("{:?}", params.q_home),
            });
        }
        let image_scale = world.image_scale();
        let home_seen = observe_move(world, &params.q_home, 0, Call::Move)?
            .map(|u| scaled(&u, image_scale))
            .ok_or(GoalBabblingError::HomeUnseen)?;
        let n = params.joint_count();
        let map = LocalLinearMap::constant(home_seen, &params.q_home, params.radius)
            .with_weight_cutoff(params.weight_cutoff);
        let noise = ExplorationNoise::new(n, params.sigma, params.sigma_delta, &mut rng);
        Ok(Self {
            image_scale,
            rng,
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

    /// The world's image units per unit tangent that every image is divided by.
    pub fn image_scale(&self) -> f64 {
        self.image_scale
    }

    /// The posture the estimate suggests for a goal the cameras see at `goal` (the learner's
    /// coordinates: world units divided by the image scale): `g(goal)`. Uses only the estimate;
    /// no noise, no movement, no learning.
    pub fn estimate(&self, goal: [f64; 4]) -> Vec<f64> {
        self.map.output(&goal)
    }

    /// The visual-feedback fine move after a gross move to `gross` that the cameras saw at `seen`
    /// (learner coordinates): `theta_f = gross + J_g (goal - seen)`, with `J_g = sum_k psi_k(goal)
    /// M_k` the estimate's own `d theta / d x*` at the goal ([`LocalLinearMap::weighted_slope`]).
    ///
    /// # Panics
    /// If `gross` does not have one angle per joint.
    pub fn fine_move(&self, goal: [f64; 4], gross: &[f64], seen: [f64; 4]) -> Vec<f64> {
        assert_eq!(
            gross.len(),
            self.map.joint_count(),
            "gross must have one angle per joint"
        );
        let mut step = vec![0.0; gross.len()];
        slope_step(&self.map.weighted_slope(&goal), &goal, &seen, &mut step);
        gross.iter().zip(&step).map(|(g, d)| g + d).collect()
    }

    /// Reaches for a goal the cameras see at `goal` (world units) with learning off: the gross
    /// move `g(goal)`, then up to `corrections.max` visual corrections through the map's own slope
    /// at the goal, `theta_k = theta_{k-1} + J_g (goal - seen_{k-1})`, each clamped into the joint
    /// limits and (as `corrections` says) undone when it does not bring what the cameras see
    /// closer to the goal, as the Kohonen-map controller's are ([`ReachTrace::run`]). Learns nothing
    /// and counts nothing.
    ///
    /// # Errors
    /// [`GoalBabblingError::JointCount`] if the world does not have the learner's joint count;
    /// [`GoalBabblingError::World`] when it fails or answers a non-finite image.
    pub fn reach_corrected<W: World + ?Sized>(
        &self,
        world: &mut W,
        goal: &Image,
        corrections: &Corrections,
        out: &mut ReachTrace,
    ) -> Result<(), GoalBabblingError> {
        check_joints(&self.params, world)?;
        let goal = scaled(goal, self.image_scale);
        // The corrections' Jacobian is the slope at the goal: the same weights as the gross move's.
        let (gross, slope) = self.map.output_and_slope(&goal);
        out.winner = None;
        let scale = self.image_scale;
        out.run(
            world,
            goal,
            &gross,
            corrections,
            self.stats.movements,
            |v| scaled(v, scale),
            |_, seen, step| slope_step(&slope, &goal, seen, step),
        )?;
        Ok(())
    }

    /// Runs `movements` arm movements of babbling ([`Learner::step`]).
    ///
    /// # Errors
    /// As [`Learner::step`]; the movements before the failing one are kept.
    pub fn babble<W: World + ?Sized>(
        &mut self,
        world: &mut W,
        movements: u64,
    ) -> Result<(), GoalBabblingError> {
        for _ in 0..movements {
            self.step(world)?;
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
    /// home was seen) and ends at a training target the world shows and the cameras see. After a
    /// line, with probability `p_home`, the arm returns home along a straight line in joint space
    /// in `home_steps` movements, each learned with `w = w_eff`. The noise
    /// takes one step of its walk after every movement. Every executed posture is clamped into
    /// the world's joint limits (and learned as executed).
    ///
    /// # Errors
    /// [`GoalBabblingError::JointCount`] if the world does not have the learner's joint count
    /// (nothing moves); [`GoalBabblingError::NoVisibleTarget`] if [`MAX_TARGET_DRAWS`] targets
    /// in a row were unseen; [`GoalBabblingError::World`] when the world fails or answers a
    /// non-finite image (the learner is as it was before the movement).
    pub fn step<W: World + ?Sized>(
        &mut self,
        world: &mut W,
    ) -> Result<StepRecord, GoalBabblingError> {
        check_joints(&self.params, world)?;
        if let Phase::NewLine { start } = self.phase {
            let to = self.draw_target(world)?;
            self.stats.lines += 1;
            self.phase = Phase::Line {
                from: start,
                to,
                next: 1,
            };
        }
        // Every arm below sets the next phase; a failed movement puts the phase back.
        let phase = std::mem::replace(&mut self.phase, Phase::NewLine { start: [0.0; 4] });
        let record = match &phase {
            Phase::Line { from, to, next } => {
                let goal = lerp4(from, to, self.line_t(*next));
                self.goal_movement(world, goal)
            }
            Phase::Home { from, next } => self.home_movement(world, from, *next),
            Phase::NewLine { .. } => unreachable!("a new line was begun above"),
        };
        let record = match record {
            Ok(record) => record,
            Err(e) => {
                self.phase = phase;
                return Err(e);
            }
        };
        self.phase = match phase {
            Phase::Line { from, to, next } if next < self.params.steps_per_line => Phase::Line {
                from,
                to,
                next: next + 1,
            },
            Phase::Line { to, .. } => {
                if self.rng.random::<f64>() < self.params.p_home {
                    self.stats.home_returns += 1;
                    Phase::Home {
                        from: record.posture.clone(),
                        next: 1,
                    }
                } else {
                    Phase::NewLine { start: to }
                }
            }
            Phase::Home { from, next } if next < self.params.home_steps => Phase::Home {
                from,
                next: next + 1,
            },
            Phase::Home { .. } => {
                // The next line starts where home was seen (or, unseen, where it was last).
                if let Some(seen) = record.seen {
                    self.home_seen = seen;
                }
                Phase::NewLine {
                    start: self.home_seen,
                }
            }
            Phase::NewLine { .. } => unreachable!("a new line was begun above"),
        };
        self.noise.drift(&mut self.rng);
        Ok(record)
    }

    fn line_t(&self, next: usize) -> f64 {
        if next == self.params.steps_per_line {
            1.0
        } else {
            next as f64 / self.params.steps_per_line as f64
        }
    }

    fn draw_target<W: World + ?Sized>(
        &mut self,
        world: &mut W,
    ) -> Result<[f64; 4], GoalBabblingError> {
        for _ in 0..MAX_TARGET_DRAWS {
            if let Some(x) = observe_target(world, Target::Training, self.stats.movements)? {
                return Ok(scaled(&x, self.image_scale));
            }
            self.stats.unseen_targets += 1;
        }
        Err(GoalBabblingError::NoVisibleTarget {
            draws: MAX_TARGET_DRAWS,
        })
    }

    /// Moves the arm to `posture` (clamped into the limits) and says what the cameras saw, in
    /// the learner's coordinates.
    fn move_to<W: World + ?Sized>(
        &self,
        world: &mut W,
        posture: &mut [f64],
    ) -> Result<Option<[f64; 4]>, WorldError> {
        clamp_into(posture, world.joint_limits());
        let seen = observe_move(world, posture, self.stats.movements, Call::Move)?;
        Ok(seen.map(|u| scaled(&u, self.image_scale)))
    }

    fn goal_movement<W: World + ?Sized>(
        &mut self,
        world: &mut W,
        goal: [f64; 4],
    ) -> Result<StepRecord, GoalBabblingError> {
        let mut inserted = self.params.prototype_site == PrototypeSite::Goal && {
            self.map.distances_into(&goal, &mut self.buffers.map.d);
            self.insert()
        };
        let mut posture = self.map.output_in(&goal, &mut self.buffers.map);
        self.noise.add_to(&goal, &mut posture);
        let seen = self.move_to(world, &mut posture)?;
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
        Ok(StepRecord {
            kind: MoveKind::Goal,
            goal: Some(goal),
            posture,
            seen,
            weight,
            error,
            inserted,
        })
    }

    fn home_movement<W: World + ?Sized>(
        &mut self,
        world: &mut W,
        from: &[f64],
        next: usize,
    ) -> Result<StepRecord, GoalBabblingError> {
        let home = &self.params.q_home;
        let mut posture: Vec<f64> = if next == self.params.home_steps {
            home.clone()
        } else {
            let t = next as f64 / self.params.home_steps as f64;
            from.iter()
                .zip(home)
                .map(|(a, b)| a + t * (b - a))
                .collect()
        };
        let seen = self.move_to(world, &mut posture)?;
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
        Ok(StepRecord {
            kind: MoveKind::Home,
            goal: None,
            posture,
            seen,
            weight,
            error,
            inserted,
        })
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

/// `J (goal - seen)` into `step`, for the Jacobian `J` (n x 4 row-major).
fn slope_step(j: &[f64], goal: &[f64; 4], seen: &[f64; 4], step: &mut [f64]) {
    let dx = sub4(goal, seen);
    for (d, row) in step.iter_mut().zip(j.chunks_exact(4)) {
        *d = row[0] * dx[0] + row[1] * dx[1] + row[2] * dx[2] + row[3] * dx[3];
    }
}

/// An image of the world in the learner's coordinates: divided by the image scale.
#[inline]
fn scaled(u: &[f64; 4], scale: f64) -> [f64; 4] {
    if scale == 1.0 {
        *u
    } else {
        u.map(|x| x / scale)
    }
}

/// `q - q_prev` into `out`.
fn joint_step<'a>(out: &'a mut Vec<f64>, q: &[f64], q_prev: &[f64]) -> &'a [f64] {
    out.clear();
    out.extend(q.iter().zip(q_prev).map(|(a, b)| a - b));
    out
}

fn check_joints<W: World + ?Sized>(
    params: &GoalBabblingParams,
    world: &W,
) -> Result<(), GoalBabblingError> {
    let (want, got) = (params.joint_count(), world.joint_count());
    if want == got {
        Ok(())
    } else {
        Err(GoalBabblingError::JointCount { want, got })
    }
}

impl world::Learner for Learner {
    fn joint_count(&self) -> usize {
        self.params.joint_count()
    }

    /// One arm movement of babbling ([`Learner::step`]).
    fn learn_in<W: World>(&mut self, world: &mut W) -> Result<u32, WorldError> {
        let r = self.step(world);
        r.map(|_| 1).map_err(|e| self.as_world_error(e, Call::Move))
    }

    fn reach_in<W: World>(
        &self,
        world: &mut W,
        target: Image,
        corrections: &Corrections,
        out: &mut ReachTrace,
    ) -> Result<(), WorldError> {
        self.reach_corrected(world, &target, corrections, out)
            .map_err(|e| self.as_world_error(e, Call::Gross))
    }
}

impl Learner {
    /// A failure as the [`world::Learner`] trait reports it: the world's own error as it is,
    /// the learner's (no target seen, a joint count) as a failed `call`.
    fn as_world_error(&self, e: GoalBabblingError, call: Call) -> WorldError {
        match e {
            GoalBabblingError::World(e) => e,
            e => WorldError {
                trial: self.stats.movements,
                call,
                problem: world::Problem::Failed(std::sync::Arc::new(e)),
            },
        }
    }
}
