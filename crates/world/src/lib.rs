//! The seam between a learner and the world it learns in: a [`World`] shows targets and answers a
//! posture with what its cameras see, as images; a [`Learner`] learns from nothing else.
//!
//! A world is whatever the user brings: a real arm with two cameras, another simulator through
//! its rendered pixels, or the project's own simulated arm and cameras (crate
//! `simulated-world`). It is stateful (a robot has a posture) and speaks images only: the 4-D
//! retinal image `(x_left, y_left, x_right, y_right)` of the target or of the end effector, in
//! the world's own image units, or nothing when a camera does not see it. It says how many
//! joints it has, their limits, and its image scale ([`World::image_scale`]), so that no
//! learning parameter depends on the unit its cameras speak.
//!
//! Where the world can say where things truly are, it also implements [`GroundTruth`]; a
//! learner is generic over [`World`] alone, so it cannot read the truth, which only the caller
//! measuring an error uses.
//!
//! ```
//! use world::{Image, Target, World};
//!
//! /// A world whose "cameras" see the two joint angles themselves, twice.
//! struct Plane;
//!
//! impl World for Plane {
//!     type Error = std::convert::Infallible;
//!     fn joint_count(&self) -> usize { 2 }
//!     fn image_scale(&self) -> f64 { 1.0 }
//!     fn target(&mut self, _: Target) -> Result<Option<Image>, Self::Error> {
//!         Ok(Some([0.1, 0.2, 0.1, 0.2]))
//!     }
//!     fn move_to(&mut self, posture: &[f64]) -> Result<Option<Image>, Self::Error> {
//!         Ok(Some([posture[0], posture[1], posture[0], posture[1]]))
//!     }
//! }
//!
//! let mut plane = Plane;
//! let seen = world::observe_move(&mut plane, &[0.3, 0.4], 0, world::Call::Gross).unwrap();
//! assert_eq!(seen, Some([0.3, 0.4, 0.3, 0.4]));
//! ```
//!
//! No I/O, printing, clock or randomness.

use std::fmt;
use std::sync::Arc;

use glam::DVec3;

mod corrections;

pub use corrections::{Corrections, ReachTrace, Stop, clamp_into, distance};

/// A retinal image: where the two cameras see a point, `(x_left, y_left, x_right, y_right)`, in
/// the world's image units (tangents of view angles for the simulated cameras, pixels for a
/// real camera).
pub type Image = [f64; 4];

/// Which target a world is asked to show.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    /// The next training target: a fresh one every call, from the world's own stream.
    Training,
    /// The `i`-th held-out target: a fixed target that depends only on `i`, never a training
    /// target, the same every time it is asked for (the test protocol's targets).
    HeldOut(usize),
}

/// A world a learner drives: it shows targets and answers a posture with what its cameras see.
///
/// Every image is in the world's own units; a learner divides each by [`World::image_scale`]
/// before it sees it. A world must answer `None` rather than a made-up image when a camera does
/// not see the point; a non-finite number in an answer is refused by the learner
/// ([`observe_move`], [`observe_target`]).
pub trait World {
    /// Why the world could not answer (a robot's fault, a simulator's exception). The project's
    /// simulated world never fails: [`std::convert::Infallible`].
    type Error: std::error::Error + Send + Sync + 'static;

    /// The number of joints `n`: the length of every posture.
    fn joint_count(&self) -> usize;

    /// The `[lo, hi]` range of every joint (radians), if the arm has limits. A learner never
    /// sends a posture outside them.
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        None
    }

    /// How many image units a change of one unit in the tangent of the view angle moves an
    /// image, near the image's centre: a pinhole camera's focal length in the image's units
    /// (pixels for a camera that answers in pixels; the simulated cameras' focal length, 1 for
    /// the shipped ones). Learning parameters measured in image units (the initial scale of
    /// `A`, a damping, a tolerance) are stated for an image scale of 1; every image a learner
    /// sees is divided by this first.
    fn image_scale(&self) -> f64;

    /// Shows a target and says where the cameras see it (`None`: a camera does not see it).
    fn target(&mut self, which: Target) -> Result<Option<Image>, Self::Error>;

    /// Puts the arm's joints at `posture` (`joint_count()` angles, within the limits) and says
    /// where the cameras see the end effector (`None`: a camera does not see it).
    fn move_to(&mut self, posture: &[f64]) -> Result<Option<Image>, Self::Error>;
}

impl<W: World + ?Sized> World for &mut W {
    type Error = W::Error;
    fn joint_count(&self) -> usize {
        (**self).joint_count()
    }
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        (**self).joint_limits()
    }
    fn image_scale(&self) -> f64 {
        (**self).image_scale()
    }
    fn target(&mut self, which: Target) -> Result<Option<Image>, Self::Error> {
        (**self).target(which)
    }
    fn move_to(&mut self, posture: &[f64]) -> Result<Option<Image>, Self::Error> {
        (**self).move_to(posture)
    }
}

/// What a world knows of where things truly are, for measuring (never for learning): a
/// learner, generic over [`World`] alone, cannot call it.
pub trait GroundTruth {
    /// Where the target last shown truly is (metres), if the world knows.
    fn target_position(&self) -> Option<DVec3>;
    /// Where the end effector truly is after the last move (metres), if the world knows.
    fn effector_position(&self) -> Option<DVec3>;
}

impl<W: GroundTruth + ?Sized> GroundTruth for &mut W {
    fn target_position(&self) -> Option<DVec3> {
        (**self).target_position()
    }
    fn effector_position(&self) -> Option<DVec3> {
        (**self).effector_position()
    }
}

/// A learner that learns in any [`World`] and reaches in it: the paper's Kohonen-map controller
/// (`visuomotor`) and the Goal Babbling baseline (`goal-babbling`), so that one test protocol
/// judges either.
pub trait Learner {
    /// The number of joints it moves.
    fn joint_count(&self) -> usize;

    /// One learning step in `world`: a trial of the Kohonen-map controller (a target, a gross
    /// and a fine move), one arm movement of Goal Babbling. Returns how many arm movements it
    /// made.
    ///
    /// # Errors
    /// When the world fails or answers a non-finite image; what was learnt before stays intact.
    fn learn_in<W: World>(&mut self, world: &mut W) -> Result<u32, WorldError>;

    /// Reaches the target the cameras see at `target` (world units) with learning off and up to
    /// `corrections.max` visual corrections, every step into `out`.
    ///
    /// # Errors
    /// When the world fails or answers a non-finite image.
    fn reach_in<W: World>(
        &self,
        world: &mut W,
        target: Image,
        corrections: &Corrections,
        out: &mut ReachTrace,
    ) -> Result<(), WorldError>;
}

/// The call to the world that failed, in words a user knows from the trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    /// Showing a training target.
    Target,
    /// Showing the `i`-th held-out target.
    HeldOut(usize),
    /// The gross move.
    Gross,
    /// The fine move.
    Fine,
    /// A learning-only probe move.
    Probe,
    /// The `k`-th correction of a reach (`k >= 1`).
    Correction(usize),
    /// A move of the learner's own (Goal Babbling's babbling, its start at home).
    Move,
}

impl fmt::Display for Call {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Call::Target => write!(f, "showing a training target (target)"),
            Call::HeldOut(i) => write!(f, "showing held-out target {i} (target)"),
            Call::Gross => write!(f, "the gross move (move)"),
            Call::Fine => write!(f, "the fine move (move)"),
            Call::Probe => write!(f, "the probe move (move)"),
            Call::Correction(k) => write!(f, "correction {k} (move)"),
            Call::Move => write!(f, "an arm movement (move)"),
        }
    }
}

/// What was wrong with a world's answer.
#[derive(Clone, Debug)]
pub enum Problem {
    /// The world failed (its error, kept for the caller to look at or re-raise).
    Failed(Arc<dyn std::error::Error + Send + Sync + 'static>),
    /// The world answered an image with a non-finite number.
    NotFinite(Image),
}

impl PartialEq for Problem {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Problem::Failed(a), Problem::Failed(b)) => {
                Arc::ptr_eq(a, b) || a.to_string() == b.to_string()
            }
            (Problem::NotFinite(a), Problem::NotFinite(b)) => {
                a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
            }
            _ => false,
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::Failed(e) => write!(f, "the world failed: {e}"),
            Problem::NotFinite(u) => write!(
                f,
                "the world answered the image {u:?}; expected 4 finite numbers, or none when a \
                 camera does not see the point"
            ),
        }
    }
}

/// A world's call that failed, with the trial it failed in. The learner's state is as it was
/// before the trial (or reach) began.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("trial {trial}, {call}: {problem}")]
pub struct WorldError {
    /// The learner's trial (or movement) counter when the call was made.
    pub trial: u64,
    /// The call.
    pub call: Call,
    /// What was wrong.
    pub problem: Problem,
}

impl WorldError {
    /// The world's own error, when it failed (rather than answering a bad image).
    pub fn source_error(&self) -> Option<&(dyn std::error::Error + Send + Sync + 'static)> {
        match &self.problem {
            Problem::Failed(e) => Some(e.as_ref()),
            Problem::NotFinite(_) => None,
        }
    }
}

fn checked<E: std::error::Error + Send + Sync + 'static>(
    answer: Result<Option<Image>, E>,
    trial: u64,
    call: Call,
) -> Result<Option<Image>, WorldError> {
    let problem = match answer {
        Ok(None) => return Ok(None),
        Ok(Some(u)) if u.iter().all(|x| x.is_finite()) => return Ok(Some(u)),
        Ok(Some(u)) => Problem::NotFinite(u),
        Err(e) => Problem::Failed(Arc::new(e)),
    };
    Err(WorldError {
        trial,
        call,
        problem,
    })
}

/// `world.move_to(posture)`, its answer checked: an image with a non-finite number, or the
/// world's failure, is a [`WorldError`] naming `call` and `trial`.
#[inline]
pub fn observe_move<W: World + ?Sized>(
    world: &mut W,
    posture: &[f64],
    trial: u64,
    call: Call,
) -> Result<Option<Image>, WorldError> {
    checked(world.move_to(posture), trial, call)
}

/// `world.target(which)`, its answer checked as [`observe_move`]'s.
#[inline]
pub fn observe_target<W: World + ?Sized>(
    world: &mut W,
    which: Target,
    trial: u64,
) -> Result<Option<Image>, WorldError> {
    let call = match which {
        Target::Training => Call::Target,
        Target::HeldOut(i) => Call::HeldOut(i),
    };
    checked(world.target(which), trial, call)
}

/// Checks what a world says of itself before a learner is built on it: at least one joint, an
/// image scale that is finite and positive, limits (if any) one finite `lo <= hi` pair per
/// joint. The error says which and what is accepted.
pub fn check_world<W: World + ?Sized>(world: &W) -> Result<(), String> {
    let n = world.joint_count();
    if n == 0 {
        return Err("joint_count: expected at least 1 joint, got 0".into());
    }
    let scale = world.image_scale();
    if !(scale.is_finite() && scale > 0.0) {
        return Err(format!(
            "image_scale: expected a finite number > 0 (the cameras' focal length in image \
             units), got {scale}"
        ));
    }
    if let Some(limits) = world.joint_limits() {
        if limits.len() != n {
            return Err(format!(
                "joint_limits: expected one [lo, hi] pair per joint ({n}), got {}",
                limits.len()
            ));
        }
        for (j, &[lo, hi]) in limits.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(format!(
                    "joint_limits[{j}]: expected finite radians with lo <= hi, got [{lo}, {hi}]"
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("the robot's arm is unplugged")]
    struct Unplugged;

    struct Faulty(Result<Option<Image>, ()>);

    impl World for Faulty {
        type Error = Unplugged;
        fn joint_count(&self) -> usize {
            2
        }
        fn image_scale(&self) -> f64 {
            1.0
        }
        fn target(&mut self, _: Target) -> Result<Option<Image>, Unplugged> {
            self.0.map_err(|()| Unplugged)
        }
        fn move_to(&mut self, _: &[f64]) -> Result<Option<Image>, Unplugged> {
            self.0.map_err(|()| Unplugged)
        }
    }

    #[test]
    fn a_failing_world_is_named_with_the_call_and_the_trial() {
        let e = observe_move(&mut Faulty(Err(())), &[0.0; 2], 17, Call::Fine).unwrap_err();
        assert_eq!(
            e.to_string(),
            "trial 17, the fine move (move): the world failed: the robot's arm is unplugged"
        );
        assert!(
            e.source_error()
                .unwrap()
                .downcast_ref::<Unplugged>()
                .is_some()
        );
        let e = observe_target(&mut Faulty(Err(())), Target::HeldOut(3), 0).unwrap_err();
        assert_eq!(e.call, Call::HeldOut(3));
    }

    #[test]
    fn non_finite_images_are_refused_and_none_is_not_an_error() {
        let nan = [0.0, f64::NAN, 0.0, 0.0];
        let e = observe_move(&mut Faulty(Ok(Some(nan))), &[0.0; 2], 3, Call::Gross).unwrap_err();
        assert_eq!(e.problem, Problem::NotFinite(nan));
        assert!(
            e.to_string()
                .starts_with("trial 3, the gross move (move): the world answered")
        );
        let inf = [f64::INFINITY, 0.0, 0.0, 0.0];
        assert!(observe_target(&mut Faulty(Ok(Some(inf))), Target::Training, 0).is_err());
        assert_eq!(
            observe_move(&mut Faulty(Ok(None)), &[0.0; 2], 0, Call::Gross),
            Ok(None)
        );
    }

    struct Described(usize, f64, Vec<[f64; 2]>);

    impl World for Described {
        type Error = std::convert::Infallible;
        fn joint_count(&self) -> usize {
            self.0
        }
        fn joint_limits(&self) -> Option<&[[f64; 2]]> {
            Some(&self.2)
        }
        fn image_scale(&self) -> f64 {
            self.1
        }
        fn target(&mut self, _: Target) -> Result<Option<Image>, Self::Error> {
            Ok(None)
        }
        fn move_to(&mut self, _: &[f64]) -> Result<Option<Image>, Self::Error> {
            Ok(None)
        }
    }

    #[test]
    fn a_world_that_describes_itself_wrongly_is_named() {
        let ok = Described(2, 300.0, vec![[-1.0, 1.0], [0.0, 0.0]]);
        assert_eq!(check_world(&ok), Ok(()));
        let e = check_world(&Described(2, 0.0, vec![[-1.0, 1.0]; 2])).unwrap_err();
        assert!(e.starts_with("image_scale:"), "{e}");
        let e = check_world(&Described(2, 1.0, vec![[-1.0, 1.0]])).unwrap_err();
        assert!(e.starts_with("joint_limits: expected one"), "{e}");
        let e = check_world(&Described(2, 1.0, vec![[-1.0, 1.0], [1.0, f64::NAN]])).unwrap_err();
        assert!(e.starts_with("joint_limits[1]:"), "{e}");
        assert!(check_world(&Described(0, 1.0, vec![])).is_err());
    }
}
