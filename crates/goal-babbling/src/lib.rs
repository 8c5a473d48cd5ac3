//! Online Goal Babbling (Rolf, Steil & Gienger, "Goal babbling permits direct learning of inverse
//! kinematics", IEEE TAMD 2010; "Online goal babbling for rapid bootstrapping of inverse models in
//! high dimensions", ICDL 2011) as a baseline learner in any [`world::World`]: the project's
//! simulated arm and cameras (crate `simulated-world`), or another world that speaks images.
//!
//! The learner knows no geometry. Its goal space is the 4-D retina space `x = (u1, v1, u2, v2)`
//! of the world's cameras (targets are what the cameras see, divided by the world's
//! [`world::World::image_scale`]), its action space the world's joint space. It learns an inverse
//! estimate `g: x* -> q` directly, from its own goal-directed movements:
//!
//! 1. **goals**: straight lines in retina coordinates between training targets the world shows
//!    ([`world::Target::Training`], from the world's own stream) and the cameras see,
//!    `steps_per_line` goals a line; after a line, with probability `p_home`, a return to the home
//!    posture `q^home` (a line in joint space of `home_steps` movements);
//! 2. **one arm movement a goal**: `q_t = g(x*_t) + E_t(x*_t)`, the estimate plus exploratory noise
//!    `E_t(x*) = A_t x* + b_t` whose entries take a normalised random walk ([`ExplorationNoise`]);
//!    the cameras see the outcome `x_t`;
//! 3. **weight** `w = w_dir * w_eff` ([`weights`]): `w_dir = 1/2 (1 + cos angle(x_t - x_{t-1},
//!    x*_t - x*_{t-1}))`, `w_eff = |x_t - x_{t-1}| / |q_t - q_{t-1}|`;
//! 4. **learning** the example `(x_t, q_t)` by a weighted online gradient step of the local linear
//!    map ([`LocalLinearMap`]): `g(x) = sum_k w_k(x) (M_k (x - c_k) + o_k) / sum_k w_k(x)`,
//!    `w_k(x) = exp(-|x - c_k|^2 / (2 d^2))`, a new prototype where none lies within `d`,
//!    initialised so that the map's output there is unchanged.
//!
//! [`Learner::step`] is one arm movement (babbling or homeward) with its learning;
//! [`Learner::babble`] many. [`Learner::estimate`] is the estimate alone, `theta_g = g(x*)`;
//! [`Learner::reach_corrected`] moves the arm there and adds visual corrections with the map's
//! own Jacobian ([`world::Corrections`]: the paper's one fine move,
//! [`world::Corrections::PAPER`], or up to `k`, [`world::Corrections::up_to`]), each
//! `theta <- theta + J_g (x* - x_observed)` with `J_g = sum_k psi_k(x*) M_k` (the inverse map's
//! `d theta / d x*` is its slope: no pseudo-inverse), every step into a [`world::ReachTrace`]. The
//! world is an argument of every call, so a tool pickup or a camera drift is a changed world from
//! some movement on.
//!
//! ```
//! use goal_babbling::{GoalBabblingParams, Learner};
//! use rand::SeedableRng;
//! use rand_chacha::ChaCha8Rng;
//! use simulated_world::{Eyes, PaperWorld, SimWorld};
//! use world::{Corrections, GroundTruth, ReachTrace};
//!
//! let PaperWorld { arm, eyes, work_space } = PaperWorld::new();
//! // The world shows training targets from its own stream; the learner keeps its own.
//! let mut targets = ChaCha8Rng::seed_from_u64(100);
//! targets.set_stream(1);
//! let mut world = SimWorld::new(arm, eyes, work_space, targets);
//! let params = GoalBabblingParams::five_joint_default(); // configs/goal-babbling-5dof.toml
//! let rng = ChaCha8Rng::seed_from_u64(100);
//! let mut learner = Learner::new(params, &mut world, rng).unwrap();
//! learner.babble(&mut world, 2000).unwrap();
//! assert_eq!(learner.stats().movements, 2000);
//!
//! let target = glam::DVec3::new(0.6, 0.1, 0.05);
//! let goal = world.eyes().see(target).unwrap();
//! let mut reach = ReachTrace::default();
//! learner
//!     .reach_corrected(&mut world, &goal, &Corrections::PAPER, &mut reach)
//!     .unwrap();
//! assert_eq!(reach.steps(), 2); // the gross move and the fine move
//! let miss = (world.effector_position().unwrap() - target).length();
//! assert!(miss < 0.03, "{miss} m"); // 5% of D = 0.6 m
//! ```
//!
//! # What is the papers' and what is ours
//!
//! From the papers (ICDL 2011 unless said): the initial estimate `g(x*) = q^home`; goals on
//! straight lines between random targets and returns to `q^home` with probability `p_home`; the
//! noise `E_t(x*) = A_t x* + b_t` with entries `~ N(0, sigma^2)` walking by `sigma_Delta` and
//! renormalised to variance `sigma^2`; the weights `w_dir`, `w_eff` and `w = w_dir * w_eff`
//! (eqs. 4-6); a locally linear map with normalised Gaussian weights over the goal space, grown by
//! a radius `d`, a new local model initialised to leave the estimate unchanged; a weighted online
//! gradient step with rate `eta`. Where the papers' text was not to hand we followed the same
//! group's reference implementation (python-goal-babbling, IRP TU Braunschweig): the cap
//! `w_eff <= 1`, a return home as a straight joint-space line learned with `w = w_eff` alone, the
//! noise's renormalisation factor `sqrt(sigma^2 / (sigma^2 + sigma_Delta^2))`.
//!
//! Ours: the goal space is the retina (the papers use the end effector's position); the Gaussian
//! width equals the insertion radius, `exp(-|x - c_k|^2 / (2 d^2))`; the slopes learn in
//! radius-scaled coordinates with their own rate `eta_slope` (the plain gradient learns them
//! `d^-2` times slower than the offsets: 11% of `D` at 5000 movements instead of 0.7%); prototypes
//! are inserted at the observed outcomes, the training inputs ([`PrototypeSite::Outcome`]; at the
//! goals, [`PrototypeSite::Goal`], learned far worse here); a new prototype's slope and the fine
//! move's Jacobian are the weighted slope `sum_k psi_k M_k` (leaving out the weights' gradient
//! terms); the noise walks once per arm movement, returns home included; a zero goal or outcome
//! step has cosine 0, a zero joint step `w_eff = 0`; an unseen outcome is not learned, nor the
//! movement after it; `max_prototypes`; the optional `weight_cutoff` (off by default), which
//! leaves out prototypes of negligible weight for speed; every number of `configs/goal-babbling-5dof.toml`, chosen
//! on development seeds 100..119 (`examples/study.rs` has the measured table).
//!
//! This crate does no I/O, prints nothing and reads no clock; randomness comes only from the RNG
//! the learner is given (its noise and its returns home) and the targets the world shows, so the
//! same seeds give the same learner to the bit.

mod learner;
mod llm;
mod noise;
mod params;
pub mod weights;

pub use learner::{Learner, MAX_TARGET_DRAWS, MoveKind, Stats, StepRecord};
pub use llm::LocalLinearMap;
pub use noise::{ExplorationNoise, standard_normal};
pub use params::{GoalBabblingParams, PrototypeSite};
pub use weights::Weight;

/// What can go wrong building or driving a learner.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GoalBabblingError {
    /// A parameter is out of its accepted range.
    #[error("{field}: expected {expected}, got {got}")]
    Invalid {
        /// The offending field.
        field: String,
        /// What is accepted.
        expected: String,
        /// What was given.
        got: String,
    },
    /// The arm does not have as many joints as `q_home` has angles.
    #[error("arm: expected {want} joints (the length of q_home), got {got}")]
    JointCount {
        /// The learner's joint count.
        want: usize,
        /// The arm's.
        got: usize,
    },
    /// The eyes cannot see the end effector at the home posture.
    #[error("q_home: expected a home posture the eyes can see, got one they cannot")]
    HomeUnseen,
    /// No target the world showed was seen by the cameras.
    #[error("the world's targets: expected targets the cameras see, got {draws} unseen in a row")]
    NoVisibleTarget {
        /// How many were shown.
        draws: usize,
    },
    /// The world failed, or answered a non-finite image.
    #[error(transparent)]
    World(#[from] world::WorldError),
}
