//! Training in a world the user brings: a map for a world that describes itself
//! ([`MapSpec::network`]), the trial loop through any [`World`] ([`train_in`]) with the
//! learning curve in the images (always) and in metres (where the world says where things truly
//! are), stoppable by its caller. A world that fails stops the loop with a [`WorldError`] naming
//! the call and the trial; the map keeps everything learnt before that trial.
//!
//! ```
//! use rand::SeedableRng;
//! use runs::driver::{self, Curve, MapSpec};
//! use simulated_world::{PaperWorld, SimWorld};
//! use std::ops::ControlFlow;
//!
//! // Any `World` will do; here the project's own simulated arm and cameras.
//! let PaperWorld { arm, eyes, work_space } = PaperWorld::new();
//! let mut world = SimWorld::new(arm, eyes, work_space, rand_chacha::ChaCha8Rng::seed_from_u64(1));
//! let spec = MapSpec::robust(vec![0.0, 0.6, -0.9, -0.6, -0.3]).planned_for(2000);
//! let mut net = spec.network(&mut world, 1).unwrap();
//! let mut curve = Curve::default();
//! let stop = |_done: u64| ControlFlow::<()>::Continue(());
//! driver::train_in(&mut net, &mut world, 2000, &mut curve, 1000, stop).unwrap();
//! assert_eq!(curve.image.len(), 2000);
//! assert!(curve.metres[1999] < curve.metres[0]);
//! ```

use std::ops::ControlFlow;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use visuomotor::{InitError, LatticeTopology, LearningParams, Network, Skip, TrialRecord};
use world::{GroundTruth, Target, World, WorldError};

use crate::traced::Traced;

/// What a map for a world of its own is made of: the lattice, how it learns, and how far its
/// initial postures spread around a home posture. Saved with the map (its origin), so that a
/// map says how it was made.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// The lattice's side lengths.
    pub lattice: Vec<usize>,
    /// The learning rule, its schedules and remedies.
    pub learning: LearningParams,
    /// A posture within the world's limits near whose end effector the targets lie: the
    /// neurons' initial postures spread around it.
    pub home: Vec<f64>,
    /// Each joint of an initial posture uniform within this many radians of `home` (and within
    /// the limits).
    pub spread: f64,
    /// The trials a run is planned for: `learning`'s schedules (`t_max`, the remedies' trial
    /// counts) are those of a run of this length ([`MapSpec::planned_for`]).
    pub trials: u64,
}

/// The robust recipe (`configs/robust-5dof.toml`) as shipped.
const ROBUST_TOML: &str = include_str!("../../../configs/robust-5dof.toml");

impl MapSpec {
    /// The same map planned for a run of `trials` trials: every trial count of the learning
    /// (`t_max`, the exploration's and the probe's first and last trials) scaled by `trials /
    /// self.trials`, so that a shorter run anneals and stops exploring in the same proportions.
    pub fn planned_for(mut self, trials: u64) -> Self {
        let f = trials.max(1) as f64 / self.trials.max(1) as f64;
        let scale = |t: u64| (t as f64 * f).round() as u64;
        let l = &mut self.learning;
        l.t_max *= f;
        if let Some(r) = &mut l.remedies {
            if let Some(e) = &mut r.exploration {
                (e.from, e.until) = (scale(e.from), scale(e.until).max(scale(e.from) + 1));
            }
            if let Some(p) = &mut r.probe {
                p.from = scale(p.from);
                p.until = p.until.map(scale);
            }
            if let Some(a) = &mut r.adapt {
                (a.from, a.reopen_at) = (scale(a.from), scale(a.reopen_at));
                (a.reopen_inputs_at, a.hold) = (scale(a.reopen_inputs_at), scale(a.hold).max(1));
            }
        }
        self.trials = trials;
        self
    }

    /// The paper's 7 x 12 x 4 lattice with the robust recipe of `configs/robust-5dof.toml`, the
    /// initial postures within 0.3 rad of `home`, planned for 10 000 trials.
    pub fn robust(home: Vec<f64>) -> Self {
        let setup = crate::config::Config::parse(ROBUST_TOML, "robust-5dof.toml".as_ref())
            .expect("the shipped robust recipe is valid");
        Self {
            lattice: setup.config.lattice.shape,
            learning: setup.config.learning,
            home,
            spread: 0.3,
            trials: setup.config.trials,
        }
    }

    /// A fresh map for `world`: [`Network::from_world`] with this lattice and learning, the
    /// initial postures around `home` (within the world's limits), the map's own draws and the
    /// remedies' noise keyed by `seed`. The map's `w` are the images of the first targets the
    /// world shows.
    ///
    /// # Errors
    /// A spec that does not fit the world (the home posture's length or limits, the lattice) is
    /// [`InitError::Invalid`] naming the field; a world that fails, [`InitError::World`].
    pub fn network<W: World + ?Sized>(
        &self,
        world: &mut W,
        seed: u64,
    ) -> Result<Network, InitError> {
        let invalid = |field: &str, expected: String, got: String| {
            InitError::Invalid(visuomotor::VisuomotorError::Invalid {
                field: field.into(),
                expected,
                got,
            })
        };
        let n = world.joint_count();
        if self.home.len() != n {
            return Err(invalid(
                "home",
                format!("one angle per joint of the world ({n})"),
                self.home.len().to_string(),
            ));
        }
        let limits = match world.joint_limits() {
            Some(l) => l.to_vec(),
            None => vec![[-std::f64::consts::PI, std::f64::consts::PI]; n],
        };
        let postures = kinematics::HomePostures::new(self.home.clone(), self.spread, limits)
            .map(kinematics::PostureSampler::Home)
            .map_err(|e| {
                invalid(
                    "home / spread",
                    "a home within the limits".into(),
                    e.to_string(),
                )
            })?;
        let lattice = som_lattice::Lattice::new(&self.lattice)
            .map_err(|e| invalid("lattice", "a valid lattice".into(), e.to_string()))?;
        let learning = crate::training::seeded(self.learning.clone(), seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        Network::from_world(
            LatticeTopology::new(lattice),
            learning,
            &postures,
            world,
            &mut rng,
        )
    }
}

/// A learning curve in a world of one's own, one number per trial: the error in the images
/// after the fine move, `|u - v_f|` in the world's image units (NaN where the target or the end
/// effector was not seen), and in metres where the world says where things truly are (NaN
/// elsewhere).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Curve {
    /// `|u - v_f|`, image units.
    pub image: Vec<f64>,
    /// `|x - x_f|`, metres.
    pub metres: Vec<f64>,
}

/// Trains `net` for `trials` trials in `world` (each a training target the world shows, then
/// [`Network::learn`]), appending each trial's errors to `curve`. `check(done)` is called with
/// the trials done every `every` trials and after the last; a `Break` stops the run there.
///
/// # Errors
/// When the world fails or answers a non-finite image: the map keeps every trial before the
/// failing one, `curve` holds their errors.
///
/// # Panics
/// If the world's joint count differs from the map's.
pub fn train_in<W: World + GroundTruth, B>(
    net: &mut Network,
    world: &mut W,
    trials: u64,
    curve: &mut Curve,
    every: u64,
    mut check: impl FnMut(u64) -> ControlFlow<B>,
) -> Result<ControlFlow<B>, WorldError> {
    let every = every.max(1);
    let mut world = Traced::new(world);
    let mut rec = TrialRecord::default();
    for t in 0..trials {
        let u = world::observe_target(&mut world, Target::Training, net.stats().trials)?;
        let outcome = net.learn(&mut world, u, &mut rec)?;
        let (image, metres) = errors(&world, outcome);
        curve.image.push(image);
        curve.metres.push(metres);
        let done = t + 1;
        if (done.is_multiple_of(every) || done == trials)
            && let ControlFlow::Break(b) = check(done)
        {
            return Ok(ControlFlow::Break(b));
        }
    }
    Ok(ControlFlow::Continue(()))
}

/// The errors of the trial `world` just traced, in the images and in metres, after the fine
/// move (after the gross move when the cameras lost the end effector there).
fn errors<W: World + GroundTruth>(world: &Traced<W>, outcome: Result<(), Skip>) -> (f64, f64) {
    let moves = world.moves();
    let Some(last) = moves.get(1).or(moves.first()) else {
        return (f64::NAN, f64::NAN);
    };
    let image = match (world.target_image(), last.seen, outcome) {
        (Some(u), Some(v), Ok(())) => world::distance(&u, &v),
        _ => f64::NAN,
    };
    let metres = match (world.target_position(), last.position) {
        (Some(x), Some(p)) => (x - p).length(),
        _ => f64::NAN,
    };
    (image, metres)
}

/// What a world said of itself when a map was made for it, kept with the map (its origin) so
/// that the map can be used again, ask and tell included, without the world at hand.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldDescription {
    /// The joint count.
    pub joints: usize,
    /// The joints' `[lo, hi]` limits, radians (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_limits: Option<Vec<[f64; 2]>>,
    /// The image scale ([`World::image_scale`]).
    pub image_scale: f64,
}

impl WorldDescription {
    /// What `world` says of itself.
    pub fn of<W: World + ?Sized>(world: &W) -> Self {
        Self {
            joints: world.joint_count(),
            joint_limits: world.joint_limits().map(<[_]>::to_vec),
            image_scale: world.image_scale(),
        }
    }
}

/// A map's origin when it was made for a world of its own: the world's description and the
/// spec it was made by (the `setup` text of [`visuomotor::Origin`], as TOML).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OwnWorld {
    /// What the world said of itself.
    pub world: WorldDescription,
    /// How the map was made.
    pub map: MapSpec,
}

impl OwnWorld {
    /// As TOML, for a map file's origin.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a description serialises")
    }

    /// From a map file's origin; `None` when the origin is not a world of its own (a config).
    pub fn from_toml(text: &str) -> Option<Self> {
        toml::from_str(text).ok()
    }
}
