//! The self-supervised visuomotor controller of Martinetz, Ritter & Schulten.
//!
//! A Kohonen map of neurons `s` (the paper's 7 x 12 x 4 lattice) each holding a point `w_s` of
//! the 4-D retinal input space, a posture `theta_s` and a Jacobian estimate `A_s` (n x 4). A
//! trial (the paper, section 2; `docs/method.md`, "The trial"):
//!
//! 1. the cameras see the target at `u`; the winner is `s = argmin_r |u - w_r|`;
//! 2. **gross move** to `theta_s`, seen at `v_i`;
//! 3. **fine move** `dtheta = A_s (u - v_i)` (**eq. 1**, [`equations::fine_move`]), seen at `v_f`;
//! 4. **eq. (3)** `A* = A_s + |dv|^-2 A_s (u - v_f) dv^T` ([`equations::jacobian_residual`],
//!    [`equations::jacobian_update`]);
//! 5. **eq. (4)** `A_r += eps' h'_rs (A* - A_r)` ([`equations::step_toward`]), first for the
//!    winner, whose new `A_s` **eq. (5)** needs: `theta* = theta_s + A_s_new (w_s - v_i)`
//!    ([`equations::posture_error`], [`equations::posture_target`]; [`Eq5Reading`]: our
//!    reading of the misprinted equation, the printed one, and a third);
//! 6. **eq. (4)** for every neuron (with [`LearningParams::share_a`]; else only the winner's
//!    step above), **eq. (6)** `theta_r += eps' h'_rs (theta* - theta_r)`
//!    ([`equations::step_toward`]) and the **Kohonen step** `w_r += eps h_rs (u - w_r)`
//!    ([`equations::kohonen_move`]), in one fused pass over the neurons (`network/fused/`) that
//!    skips those whose update changes no bit. The tests hold it to the plain update,
//!    [`equations::share_output`] and [`som_lattice::kohonen_step`] for every neuron, bit for bit.
//!
//! [`Network::learn`] is that trial, top to bottom, and [`Network::reach_corrected`] with
//! [`world::Corrections::PAPER`] its two moves alone.
//! [`LearningParams::remedies`] (off by default, not the paper's) switches on remedies for the
//! seeds the paper's rule leaves unconverged: exploration noise on the fine move, a
//! learning-only probe move, a Widrow-Hoff step or a damping of eq. (3), a trust region on the
//! fine move ([`Remedies`]); their noise comes from per-trial streams keyed by the table's seed.
//! One more remedy, [`Remedies::whiten`], changes what the learner sees rather than how it
//! learns: every image passes through a [`Whitening`] `u' = T (u - m)` estimated from the
//! images of the initial `w`, so that cameras that see depth poorly (close together, or far
//! away) learn as the default ones do.
//! The predecessors' rule ([`Rule::Old`]) is here for comparison. Eq. (2) is the quadratic error
//! whose optimal-step descent eq. (3) is.
//!
//! The world is behind one small trait of the [`world`] crate, [`world::World`]: it shows
//! targets and answers a posture with what its cameras see, as images, and the learner learns
//! from nothing else (it never sees a 3-D point). A trial is driven through a world
//! ([`Network::learn`]) or, by a caller who owns the loop, move by move ([`Network::begin_trial`],
//! [`Network::tell`]); both give the same map to the bit. The map's neighbourhood is behind
//! [`Topology`] (implemented for the [`som_lattice`] lattice). A tool pickup or a camera drift
//! is a change to the world between trials.
//!
//! [`PaperMap`] holds the paper's map (its lattice and initial postures); a run of 100 trials in
//! the project's simulated world (crate `simulated-world`):
//!
//! ```
//! use rand::SeedableRng;
//! use simulated_world::{PaperWorld, SimWorld};
//! use visuomotor::{LearningParams, PaperMap, TrialRecord};
//! use world::{Target, World};
//!
//! let PaperWorld { arm, eyes, work_space } = PaperWorld::new();
//! let mut sim = SimWorld::new(arm, eyes, work_space, rand_chacha::ChaCha8Rng::seed_from_u64(7));
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
//! let mut net = PaperMap::new().network(LearningParams::paper_default(), &mut sim, &mut rng).unwrap();
//! let mut rec = TrialRecord::default();
//! for _ in 0..100 {
//!     let u = sim.target(Target::Training).unwrap();
//!     // A move the cameras cannot see (off a retina) skips the trial; it is counted.
//!     let _skipped = net.learn(&mut sim, u, &mut rec).unwrap();
//! }
//! assert_eq!(net.stats().trials, 100);
//! assert!(net.is_finite());
//! ```
//!
//! This crate does no I/O, prints nothing and reads no clock; randomness comes only from the
//! caller's RNG, so the same seed gives the same network to the bit.

pub mod equations;
mod map_file;
mod network;
mod paper;
mod params;
mod topology;
mod whitening;

pub use map_file::{FORMAT_VERSION, MapFile, Origin, Verdict};
pub use network::{
    Adaptation, Episode, INIT_TRIES, Init, InitError, Network, Next, OutOfTurn, Skip, Stats,
    TrialRecord,
};
pub use paper::PaperMap;
pub use params::{
    Adapt, Eq5Reading, Exploration, LearningParams, Neighbourhood, Probe, Remedies, Rule,
};
pub use topology::{LatticeTopology, Topology};
pub use whitening::Whitening;
pub use world::{Corrections, ReachTrace, Stop};

/// What can go wrong building, configuring or loading a network.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VisuomotorError {
    /// A value is out of its accepted range.
    #[error("{field}: expected {expected}, got {got}")]
    Invalid {
        /// The offending field.
        field: String,
        /// What is accepted.
        expected: String,
        /// What was given.
        got: String,
    },
    /// A saved map cannot be read back.
    #[error("map file: {0}")]
    MapFormat(String),
}
