//! The network of the paper: one neuron per lattice node holding `w_s`, `theta_s` and `A_s`,
//! and the learning trial that adapts them, [`Network::learn`]: eqs. (1) and (3)-(6) and the
//! Kohonen step, each a call into [`crate::equations`]. Its last step, eqs. (4) and (6) and the
//! Kohonen step over every neuron, runs as one fused pass (`fused`); `reference` is the same
//! trial written plainly, which the tests hold it to, bit for bit.

use kinematics::PostureSampler;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};
use world::Image;

use crate::VisuomotorError;
use crate::params::{ActiveRemedies, LearningParams};
use crate::topology::{LatticeTopology, Topology};
use crate::whitening::Whitening;

/// Why a trial was skipped. A skipped trial leaves the network untouched (but for its counters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Skip {
    /// The cameras cannot see the target.
    #[error("the cameras cannot see the target")]
    TargetUnseen,
    /// The cameras cannot see the end effector after the gross move.
    #[error("the cameras cannot see the end effector after the gross move")]
    GrossUnseen,
    /// The cameras cannot see the end effector after the fine move.
    #[error("the cameras cannot see the end effector after the fine move")]
    FineUnseen,
}

impl Skip {
    /// Whether the arm moved before the trial was skipped. Then the record's `theta_fine` and
    /// `x_fine` say where it ended (after an unseen gross move, where the gross move put it).
    pub fn arm_moved(self) -> bool {
        !matches!(self, Skip::TargetUnseen)
    }
}

/// Counts kept by the network over its life (saved with the map).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stats {
    /// Learning trials attempted, skipped ones included: the schedules' position `t`.
    pub trials: u64,
    /// Trials whose eq. (3) update was skipped (`|dv|` too small, or a non-finite result).
    pub a_updates_skipped: u64,
    /// Trials skipped because the target was not seen.
    pub unseen_target: u64,
    /// Trials skipped because the end effector was not seen after the gross move.
    pub unseen_gross: u64,
    /// Trials skipped because the end effector was not seen after the fine move.
    pub unseen_fine: u64,
    /// Trials whose `theta*` (eq. 5) was not finite, so that eq. (6) was skipped.
    pub theta_updates_skipped: u64,
    /// Probe moves made (the remedy [`crate::Probe`]): learning-only arm movements. Not written
    /// when 0, so files without remedies keep their bytes.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub probe_moves: u64,
    /// Probe moves whose end effector the cameras did not see (eq. (3) skipped; also counted in
    /// `a_updates_skipped`). Not written when 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub unseen_probe: u64,
}

fn is_zero(x: &u64) -> bool {
    *x == 0
}

/// The noise stream of trial `t` for the remedies: ChaCha8 keyed by `seed`, stream `2^63 + t`
/// (see [`crate::Remedies`]; never the low streams 0, 1 that callers use for the initial map
/// and the targets, even with the same seed).
pub(crate) fn remedy_rng(seed: u64, trial: u64) -> rand_chacha::ChaCha8Rng {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream((1 << 63) | trial);
    rng
}

/// Adds `N(0, sigma^2)` to every entry of `x`, each normal by Box-Muller from two uniform draws
/// (`sqrt(-2 ln u1) cos(2 pi u2)`, `u1` in `(0, 1]`).
pub(crate) fn add_normals<R: Rng>(rng: &mut R, sigma: f64, x: &mut [f64]) {
    for xk in x {
        let u1 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random();
        *xk += sigma * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
    }
}

impl Stats {
    /// Counts a skipped trial.
    fn count(&mut self, skip: Skip) {
        match skip {
            Skip::TargetUnseen => self.unseen_target += 1,
            Skip::GrossUnseen => self.unseen_gross += 1,
            Skip::FineUnseen => self.unseen_fine += 1,
        }
    }
}

/// Everything one trial did, in the learner's own coordinates (every image divided by the
/// world's image scale and, with whitening, whitened). It holds no ground truth: where the target
/// and the end effector truly were is the world's to say. Its buffers are reused from trial to
/// trial, and it carries a trial between its moves ([`Network::begin_trial`], [`Network::tell`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrialRecord {
    /// The trial's index `t` (the schedules' position when it ran).
    pub trial: u64,
    /// The target's image `u`.
    pub u: [f64; 4],
    /// The winner `s`.
    pub winner: usize,
    /// The gross posture `theta_s` (clamped into the joint limits).
    pub theta_gross: Vec<f64>,
    /// The end effector seen after the gross move.
    pub v_i: [f64; 4],
    /// The posture after the fine move, `theta_s + dtheta` (after an unseen gross move, the
    /// gross posture: there is no fine move without `v_i`).
    pub theta_fine: Vec<f64>,
    /// The end effector seen after the fine move.
    pub v_f: [f64; 4],
    /// Whether eq. (3) was skipped on this trial.
    pub a_update_skipped: bool,
    /// Whether a probe move (the remedy [`crate::Probe`]) was made after the fine move.
    pub probed: bool,
    /// The posture after the probe, `theta_fine + A_s (u - v_f) + xi` (when `probed`).
    pub theta_probe: Vec<f64>,
    /// The end effector seen after the probe (`None` when unseen or no probe).
    pub v_probe: Option<[f64; 4]>,
    /// Whether a joint limit cut the fine move (or the probe): then eq. (3) learnt from the move
    /// executed, `theta_fine - theta_gross`, not from eq. (1)'s.
    pub clamped: bool,
    /// Where the trial is between its moves.
    pub(crate) phase: Phase,
    /// The world's joint limits for this trial (empty: none).
    pub(crate) limits: Vec<[f64; 2]>,
}

/// A record's joint limits as the clamp takes them (empty: none).
pub(crate) fn limits_of(limits: &[[f64; 2]]) -> Option<&[[f64; 2]]> {
    (!limits.is_empty()).then_some(limits)
}

/// Where a trial is between its moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum Phase {
    /// No trial under way.
    #[default]
    Idle,
    /// The gross move was asked for; its image is awaited.
    Gross,
    /// The fine move was asked for.
    Fine,
    /// The probe move was asked for.
    Probe,
}

/// The self-organising visuomotor network: per-neuron state stored as contiguous arrays indexed
/// by neuron (`w[s]`, `theta[s * n ..]`, `a[s * 4n ..]`), the learning parameters and the counters.
#[derive(Clone, Debug)]
pub struct Network<T: Topology = LatticeTopology> {
    pub(crate) topology: T,
    pub(crate) joints: usize,
    pub(crate) w: Vec<[f64; 4]>,
    pub(crate) theta: Vec<f64>,
    pub(crate) a: Vec<f64>,
    pub(crate) params: LearningParams,
    pub(crate) stats: Stats,
    /// The world's image units per unit tangent ([`world::World::image_scale`]): every image is
    /// divided by it before the learner sees it.
    pub(crate) image_scale: f64,
    /// The transform every image passes through before the learner sees it (the remedy
    /// [`crate::Remedies::whiten`]); `w` and `A` are in its coordinates.
    pub(crate) whitening: Option<Whitening>,
    /// The change detector's state (the remedy [`crate::Remedies::adapt`]), from the first
    /// trial it observed.
    pub(crate) adaptation: Option<Adaptation>,
    scratch: Scratch,
}

#[derive(Clone, Debug, Default)]
struct Scratch {
    h: Vec<f64>,
    h_out: Vec<f64>,
    a_star: Vec<f64>,
    /// The winner's `A_s` after eq. (4), for eq. (5).
    a_new: Vec<f64>,
    theta_star: Vec<f64>,
    /// The executed fine move (remedies only).
    dtheta: Vec<f64>,
    /// The executed probe move (remedies only).
    dtheta_probe: Vec<f64>,
    /// The remedies in force on the trial under way.
    active: Option<ActiveRemedies>,
    /// The remedies' noise stream of the trial under way, kept between its fine move and its
    /// probe.
    rng: Option<rand_chacha::ChaCha8Rng>,
    /// The record of [`world::Learner::learn_in`]'s trials.
    rec: TrialRecord,
    /// The box pass's tables and floors (lattice topologies).
    boxes: fused::BoxScratch,
    /// `w` transposed for the winner search, kept in step with `w` (or marked as lagging).
    winners: fused::Winners,
}

impl Scratch {
    fn new(w: &[[f64; 4]], joints: usize) -> Self {
        let nodes = w.len();
        Self {
            h: vec![0.0; nodes],
            h_out: vec![0.0; nodes],
            a_star: vec![0.0; joints * 4],
            a_new: vec![0.0; joints * 4],
            theta_star: vec![0.0; joints],
            dtheta: vec![0.0; joints],
            dtheta_probe: vec![0.0; joints],
            active: None,
            rng: None,
            rec: TrialRecord::default(),
            boxes: fused::BoxScratch::default(),
            winners: fused::Winners::new(w),
        }
    }
}

impl<T: Topology> Network<T> {
    /// A network from its parts; checks the lengths, that every number is finite, and the params.
    ///
    /// `theta` holds `n` angles per neuron and `a` holds `4 n` entries per neuron (row-major `n x 4`).
    /// `w` and `A` are in retina coordinates: with whitening ([`crate::Remedies::whiten`]) the
    /// transform is estimated from this `w` and the map re-expressed in its coordinates
    /// ([`Network::rewhiten`]).
    pub fn from_parts(
        topology: T,
        joints: usize,
        w: Vec<[f64; 4]>,
        theta: Vec<f64>,
        a: Vec<f64>,
        params: LearningParams,
    ) -> Result<Self, VisuomotorError> {
        let whiten = params.whitens();
        let mut net = Self::assemble(topology, joints, w, theta, a, params, None)?;
        if whiten {
            let by = Whitening::estimate(&net.w, net.spreads())?;
            net.re_express(Some(by));
        }
        Ok(net)
    }

    /// [`Network::from_parts`] with `w` and `A` already in the coordinates of `whitening`
    /// (which the params must ask for exactly when it is given).
    pub(crate) fn assemble(
        topology: T,
        joints: usize,
        w: Vec<[f64; 4]>,
        theta: Vec<f64>,
        a: Vec<f64>,
        params: LearningParams,
        whitening: Option<Whitening>,
    ) -> Result<Self, VisuomotorError> {
        params.validate()?;
        if params.whitens() != whitening.is_some() {
            return Err(VisuomotorError::Invalid {
                field: "whitening".into(),
                expected: format!(
                    "a transform exactly when learning.remedies.whiten is on (it is {})",
                    params.whitens()
                ),
                got: if whitening.is_some() {
                    "a transform"
                } else {
                    "none"
                }
                .into(),
            });
        }
        let nodes = topology.node_count();
        if joints < 2 {
            return Err(VisuomotorError::Invalid {
                field: "joints".into(),
                expected: "at least 2".into(),
                got: joints.to_string(),
            });
        }
        for (field, len, want) in [
            ("w", w.len(), nodes),
            ("theta", theta.len(), nodes * joints),
            ("a", a.len(), nodes * joints * 4),
        ] {
            if len != want {
                return Err(VisuomotorError::Invalid {
                    field: field.into(),
                    expected: format!("{want} numbers ({nodes} neurons, {joints} joints)"),
                    got: len.to_string(),
                });
            }
        }
        let finite = |field: &str, xs: &[f64], per: usize| -> Result<(), VisuomotorError> {
            match xs.iter().position(|x| !x.is_finite()) {
                None => Ok(()),
                Some(i) => Err(VisuomotorError::Invalid {
                    field: format!("{field}[{}][{}]", i / per, i % per),
                    expected: "a finite number".into(),
                    got: xs[i].to_string(),
                }),
            }
        };
        finite("w", w.as_flattened(), 4)?;
        finite("theta", &theta, joints)?;
        finite("a", &a, joints * 4)?;
        Ok(Self {
            scratch: Scratch::new(&w, joints),
            topology,
            joints,
            w,
            theta,
            a,
            params,
            stats: Stats::default(),
            image_scale: 1.0,
            whitening,
            adaptation: None,
        })
    }

    /// The paper's initialisation (`docs/method.md`): `w_s` the images of targets the world
    /// showed, `theta_s` random postures (convex ones for the paper's arm), `A_s` uniform in
    /// `[-a, a]` with `a = params.a_init_scale` (never zero: with `A = 0` nothing is ever
    /// learnt). The images are divided by `init.image_scale` first, as every image the map sees
    /// is.
    ///
    /// With whitening ([`crate::Remedies::whiten`]) the transform is estimated from these `w`,
    /// which are then whitened; `A_s` is drawn in whitened units.
    ///
    /// The draws come from `rng` in a fixed order (all `theta`, then all `A`).
    ///
    /// # Errors
    /// Invalid `params`; not one image per neuron; an image scale that is not finite and
    /// positive; images that do not span three dimensions (with whitening).
    pub fn random<R: Rng + ?Sized>(
        topology: T,
        joints: usize,
        params: LearningParams,
        init: Init<'_>,
        rng: &mut R,
    ) -> Result<Self, VisuomotorError> {
        let nodes = topology.node_count();
        check_scale(init.image_scale)?;
        if init.images.len() != nodes {
            return Err(VisuomotorError::Invalid {
                field: "images".into(),
                expected: format!("one image per neuron ({nodes})"),
                got: init.images.len().to_string(),
            });
        }
        let scale = init.image_scale;
        let mut w: Vec<[f64; 4]> = init.images.iter().map(|u| u.map(|x| x / scale)).collect();
        let mut theta = Vec::with_capacity(nodes * joints);
        for _ in 0..nodes {
            let posture = init.postures.sample(joints, rng);
            debug_assert!(
                !matches!(init.postures, PostureSampler::Convex(_))
                    || kinematics::is_convex(&posture)
            );
            theta.extend_from_slice(&posture);
        }
        let s = params.a_init_scale;
        let a = (0..nodes * joints * 4)
            .map(|_| rng.random_range(-s..=s))
            .collect();
        let spreads = whiten::spreads_of(&topology);
        let whitening = (params.whitens())
            .then(|| Whitening::estimate(&w, spreads))
            .transpose()?;
        if let Some(by) = &whitening {
            for u in &mut w {
                *u = by.apply(u);
            }
        }
        let mut net = Self::assemble(topology, joints, w, theta, a, params, whitening)?;
        net.image_scale = scale;
        Ok(net)
    }

    /// A fresh map for `world`: its `w` the images of the first targets the world shows (as
    /// many as there are neurons; an unseen target is skipped), then [`Network::random`] with
    /// the world's joint count and image scale.
    ///
    /// # Errors
    /// [`InitError::World`] when the world fails or answers a non-finite image;
    /// [`InitError::Unseen`] when 1000 targets in a row are unseen; [`InitError::Invalid`] as
    /// [`Network::random`] (a world whose description [`world::check_world`] refuses among them).
    pub fn from_world<W: world::World + ?Sized, R: Rng + ?Sized>(
        topology: T,
        params: LearningParams,
        postures: &PostureSampler,
        world: &mut W,
        rng: &mut R,
    ) -> Result<Self, InitError> {
        world::check_world(world).map_err(|e| {
            InitError::Invalid(VisuomotorError::Invalid {
                field: "world".into(),
                expected: "a world that describes itself".into(),
                got: e,
            })
        })?;
        let nodes = topology.node_count();
        let mut images = Vec::with_capacity(nodes);
        let mut unseen = 0;
        while images.len() < nodes {
            match world::observe_target(world, world::Target::Training, 0)? {
                Some(u) => {
                    images.push(u);
                    unseen = 0;
                }
                None => {
                    unseen += 1;
                    if unseen == INIT_TRIES {
                        return Err(InitError::Unseen { tries: unseen });
                    }
                }
            }
        }
        let init = Init {
            images: &images,
            image_scale: world.image_scale(),
            postures,
        };
        Ok(Self::random(
            topology,
            world.joint_count(),
            params,
            init,
            rng,
        )?)
    }

    /// The world's image units per unit tangent that this map divides every image by
    /// ([`world::World::image_scale`]).
    pub fn image_scale(&self) -> f64 {
        self.image_scale
    }

    /// An image `u` of the world (its units) as this map sees it: divided by the image scale,
    /// then whitened if the map whitens.
    #[inline]
    pub fn as_seen(&self, u: &Image) -> Image {
        let scale = self.image_scale;
        let u = if scale == 1.0 {
            *u
        } else {
            u.map(|x| x / scale)
        };
        match &self.whitening {
            Some(t) => t.apply(&u),
            None => u,
        }
    }

    /// The number of joints `n`.
    pub fn joints(&self) -> usize {
        self.joints
    }
    /// The number of neurons.
    pub fn node_count(&self) -> usize {
        self.w.len()
    }
    /// The topology.
    pub fn topology(&self) -> &T {
        &self.topology
    }
    /// The change detector's state ([`crate::Remedies::adapt`]), once it has observed a trial.
    pub fn adaptation(&self) -> Option<&Adaptation> {
        self.adaptation.as_ref()
    }

    /// The learning parameters.
    pub fn params(&self) -> &LearningParams {
        &self.params
    }
    /// Replaces the learning parameters (e.g. to switch the rule of a trained map).
    ///
    /// Switching whitening ([`crate::Remedies::whiten`]) on estimates the transform from the
    /// map's `w` and re-expresses the map in its coordinates; switching it off re-expresses the
    /// map in retina coordinates. Either way the map reaches the same postures but for the
    /// winner search ([`Network::rewhiten`]).
    pub fn set_params(&mut self, params: LearningParams) -> Result<(), VisuomotorError> {
        params.validate()?;
        self.whiten_for(&params)?;
        self.params = params;
        Ok(())
    }

    /// The counters.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }
    /// `w_s`: neuron `s`'s point in the 4-D input space.
    pub fn w(&self, s: usize) -> &[f64; 4] {
        &self.w[s]
    }
    /// All `w`, indexed by neuron.
    pub fn ws(&self) -> &[[f64; 4]] {
        &self.w
    }
    /// `theta_s`: neuron `s`'s posture.
    pub fn theta(&self, s: usize) -> &[f64] {
        &self.theta[s * self.joints..(s + 1) * self.joints]
    }
    /// `A_s`: neuron `s`'s Jacobian estimate, row-major `n x 4`.
    pub fn a(&self, s: usize) -> &[f64] {
        let m = self.joints * 4;
        &self.a[s * m..(s + 1) * m]
    }

    /// Every number of the map, in storage order: all `w`, then all `theta`, then all `A`.
    pub fn numbers(&self) -> impl Iterator<Item = f64> + '_ {
        self.w
            .as_flattened()
            .iter()
            .chain(&self.theta)
            .chain(&self.a)
            .copied()
    }

    /// Whether every number in the network is finite.
    pub fn is_finite(&self) -> bool {
        self.numbers().all(f64::is_finite)
    }

    /// Whether the winner search's index lags behind `w`: a trial whose neighbourhood moves most
    /// of the lattice leaves it so, for the next trial's search to scan `w` (the same winner)
    /// instead of the index being refilled.
    pub fn winner_index_lags(&self) -> bool {
        self.scratch.winners.lags()
    }

    /// Brings the winner search's index up to date with `w` ([`Network::winner_index_lags`]):
    /// worth it before many reaches with learning off. Changes no result.
    pub fn sync_winner_index(&mut self) {
        if self.scratch.winners.lags() {
            self.scratch.winners.refill(&self.w);
        }
    }

    /// The winner `s = argmin_r |u - w_r|`.
    pub fn winner(&self, u: &[f64; 4]) -> usize {
        let s = self.scratch.winners.winner(&self.w, u);
        debug_assert_eq!(s, som_lattice::winner(&self.w, u));
        s
    }

    /// Lattice smoothness (`docs/method.md`, "Measures"): the mean `|theta_r - theta_r'|` over adjacent neurons.
    pub fn lattice_smoothness(&self) -> f64 {
        let pairs = self.topology.adjacent_pairs();
        if pairs.is_empty() {
            return 0.0;
        }
        let sum: f64 = pairs
            .iter()
            .map(|&(r, q)| {
                self.theta(r)
                    .iter()
                    .zip(self.theta(q))
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum();
        sum / pairs.len() as f64
    }
}

/// `dtheta = to - from`: the move an arm executed.
fn executed(dtheta: &mut Vec<f64>, to: &[f64], from: &[f64]) {
    dtheta.clear();
    dtheta.extend(to.iter().zip(from).map(|(t, f)| t - f));
}

/// What [`Network::random`] starts from besides its own draws.
#[derive(Clone, Copy)]
pub struct Init<'a> {
    /// One image per neuron, in the world's units: the images of targets the world showed
    /// (for `w`).
    pub images: &'a [Image],
    /// The world's image scale ([`world::World::image_scale`]).
    pub image_scale: f64,
    /// The sampler of initial postures (for `theta`).
    pub postures: &'a PostureSampler,
}

/// How many targets in a row [`Network::from_world`] accepts unseen.
pub const INIT_TRIES: usize = 1000;

/// Why a map could not be built from a world's images ([`Network::from_world`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum InitError {
    /// The world failed, or answered a non-finite image.
    #[error(transparent)]
    World(#[from] world::WorldError),
    /// The world showed no target the cameras saw, `tries` in a row.
    #[error("the world's targets: expected targets the cameras see, got {tries} in a row unseen")]
    Unseen {
        /// How many targets in a row were unseen.
        tries: usize,
    },
    /// The parameters or the world's description cannot be used.
    #[error(transparent)]
    Invalid(#[from] VisuomotorError),
}

/// Checks an image scale: finite and positive.
pub(crate) fn check_scale(scale: f64) -> Result<(), VisuomotorError> {
    if scale.is_finite() && scale > 0.0 {
        Ok(())
    } else {
        Err(VisuomotorError::Invalid {
            field: "image_scale".into(),
            expected: "a finite number > 0 (the cameras' focal length in image units)".into(),
            got: scale.to_string(),
        })
    }
}

mod adapt;
mod corrections;
mod fused;
mod trial;
mod whiten;

pub use adapt::{Adaptation, Episode};
pub use trial::{Next, OutOfTurn};
#[cfg(test)]
mod reference;
#[cfg(test)]
mod tests;
