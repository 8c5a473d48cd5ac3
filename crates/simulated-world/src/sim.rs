//! [`SimWorld`]: a simulated body and eyes as a [`World`], with its targets and its ground truth.

use std::convert::Infallible;

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use world::{GroundTruth, Image, Target, World};

use crate::{Body, Eyes, WorkSpace};

/// The seed of the held-out targets' stream: one seed for every world, so that every learner
/// and every seed is tested on the same targets of a box.
pub const HELD_OUT_SEED: u64 = 0x7e57;
/// The stream of the held-out targets (a run's own streams are 0, 1 and 2).
pub const HELD_OUT_STREAM: u64 = 3;

/// The first `count` held-out targets of a work space: uniform in the box, from the fixed
/// stream [`HELD_OUT_SEED`] / [`HELD_OUT_STREAM`], the same for every world of that box.
pub fn held_out_targets(work_space: &WorkSpace, count: usize) -> Vec<DVec3> {
    let mut rng = held_out_rng();
    (0..count).map(|_| work_space.sample(&mut rng)).collect()
}

fn held_out_rng() -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(HELD_OUT_SEED);
    rng.set_stream(HELD_OUT_STREAM);
    rng
}

/// A box the eyes do not see: the initial map's images could not be drawn from it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("work_space: expected a box the cameras see, got {tries} targets in a row unseen")]
pub struct UnseenBox {
    /// How many targets were drawn in a row that the eyes did not see.
    pub tries: usize,
}

/// A simulated body seen by simulated eyes, as a [`World`]: training targets uniform in a work
/// space from a random stream `R` (a seeded ChaCha8, or a borrowed one), held-out targets from the fixed stream of
/// [`held_out_targets`], and the true positions of the last target and the end effector
/// ([`GroundTruth`]). It never fails.
///
/// Eyes that are not ideal ([`Eyes::is_ideal`]: pixels, noise, a marker the arm hides) draw
/// their noise from streams keyed by the world's noise seed ([`SimWorld::with_noise_seed`]) and
/// the target: the `t`-th training target's stream `t`, held-out target `i`'s stream `2^62 +
/// i`, each drawn in order from the target's image through every move until the next target.
/// So a target and the moves that reach for it see the same noise whatever was shown before,
/// and a test of held-out targets touches no training noise.
#[derive(Clone, Debug)]
pub struct SimWorld<B, E, R = ChaCha8Rng> {
    body: B,
    eyes: E,
    work_space: WorkSpace,
    training: R,
    held_out: HeldOut,
    target: Option<DVec3>,
    effector: Option<DVec3>,
    /// Training targets shown so far.
    shown: u64,
    noise_seed: u64,
    /// The noise stream of the target shown last (eyes that are not ideal only).
    noise: Option<ChaCha8Rng>,
}

/// The first noise stream of the held-out targets (training targets count up from 0).
const HELD_OUT_NOISE: u64 = 1 << 62;

/// The held-out targets drawn so far (the stream is drawn lazily, always in order).
#[derive(Clone, Debug)]
struct HeldOut {
    rng: ChaCha8Rng,
    points: Vec<DVec3>,
}

impl<B: Body, E: Eyes, R: Rng> SimWorld<B, E, R> {
    /// A world of `body` seen by `eyes`, its training targets uniform in `work_space` drawn
    /// from `training`.
    pub fn new(body: B, eyes: E, work_space: WorkSpace, training: R) -> Self {
        Self {
            body,
            eyes,
            work_space,
            training,
            held_out: HeldOut {
                rng: held_out_rng(),
                points: Vec::new(),
            },
            target: None,
            effector: None,
            shown: 0,
            noise_seed: 0,
            noise: None,
        }
    }

    /// The same world with its noise keyed by `seed` (0 by default); ideal eyes draw none.
    pub fn with_noise_seed(mut self, seed: u64) -> Self {
        self.noise_seed = seed;
        self
    }

    /// The body.
    pub fn body(&self) -> &B {
        &self.body
    }
    /// The eyes.
    pub fn eyes(&self) -> &E {
        &self.eyes
    }
    /// The box of targets.
    pub fn work_space(&self) -> &WorkSpace {
        &self.work_space
    }
    /// Replaces the body from now on (a tool picked up, a base that moved).
    pub fn set_body(&mut self, body: B) {
        self.body = body;
    }
    /// Replaces the eyes from now on (a camera that turned).
    pub fn set_eyes(&mut self, eyes: E) {
        self.eyes = eyes;
    }

    /// The `i`-th held-out target.
    pub fn held_out(&mut self, i: usize) -> DVec3 {
        let h = &mut self.held_out;
        while h.points.len() <= i {
            h.points.push(self.work_space.sample(&mut h.rng));
        }
        h.points[i]
    }
}

/// `count` images of targets uniform in `work_space` drawn from `rng`, each drawn again while
/// `eyes` do not see it: what a map's initial `w` is spread over. Draws three numbers a target,
/// in order (and, for eyes that are not ideal, the image's noise after them).
///
/// # Errors
/// [`UnseenBox`] when 1000 targets in a row are unseen.
pub fn images_of_targets<E: Eyes + ?Sized, R: Rng + ?Sized>(
    eyes: &E,
    work_space: &WorkSpace,
    count: usize,
    rng: &mut R,
) -> Result<Vec<Image>, UnseenBox> {
    const TRIES: usize = 1000;
    let mut images = Vec::with_capacity(count);
    while images.len() < count {
        let mut tries = 0;
        let u = loop {
            if let Some(u) = eyes.see(work_space.sample(rng)) {
                break if eyes.is_ideal() {
                    u
                } else {
                    eyes.observe(u, &mut &mut *rng)
                };
            }
            tries += 1;
            if tries == TRIES {
                return Err(UnseenBox { tries });
            }
        };
        images.push(u);
    }
    Ok(images)
}

impl<B: Body, E: Eyes, R: Rng> World for SimWorld<B, E, R> {
    type Error = Infallible;

    fn joint_count(&self) -> usize {
        self.body.joint_count()
    }

    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        self.body.joint_limits()
    }

    fn image_scale(&self) -> f64 {
        self.eyes.image_scale()
    }

    #[inline]
    fn target(&mut self, which: Target) -> Result<Option<Image>, Infallible> {
        let (x, stream) = match which {
            Target::Training => {
                self.shown += 1;
                (self.work_space.sample(&mut self.training), self.shown - 1)
            }
            Target::HeldOut(i) => (self.held_out(i), HELD_OUT_NOISE | i as u64),
        };
        self.target = Some(x);
        if self.eyes.is_ideal() {
            return Ok(self.eyes.see(x));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.noise_seed);
        rng.set_stream(stream);
        let rng = self.noise.insert(rng);
        Ok(self.eyes.see(x).map(|u| self.eyes.observe(u, rng)))
    }

    #[inline]
    fn move_to(&mut self, posture: &[f64]) -> Result<Option<Image>, Infallible> {
        let x = self.body.end_effector(posture);
        self.effector = Some(x);
        if self.eyes.is_ideal() {
            return Ok(self.eyes.see(x));
        }
        let Some(u) = self.eyes.see(x) else {
            return Ok(None);
        };
        if self.eyes.hidden(x, &self.body.links(posture)) {
            return Ok(None);
        }
        let seed = self.noise_seed;
        let rng = self
            .noise
            .get_or_insert_with(|| ChaCha8Rng::seed_from_u64(seed));
        Ok(Some(self.eyes.observe(u, rng)))
    }
}

impl<B, E, R> GroundTruth for SimWorld<B, E, R> {
    fn target_position(&self) -> Option<DVec3> {
        self.target
    }
    fn effector_position(&self) -> Option<DVec3> {
        self.effector
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PaperWorld;

    fn paper(seed: u64) -> SimWorld<kinematics::Arm, stereo_vision::StereoPair> {
        let PaperWorld {
            arm,
            eyes,
            work_space,
        } = PaperWorld::new();
        SimWorld::new(arm, eyes, work_space, ChaCha8Rng::seed_from_u64(seed))
    }

    #[test]
    fn training_targets_come_from_the_stream_and_held_out_ones_are_fixed() {
        let (mut a, mut b) = (paper(1), paper(1));
        let ws = *a.work_space();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let u = a.target(Target::Training).unwrap();
        assert_eq!(a.target_position(), Some(ws.sample(&mut rng)));
        assert_eq!(u, b.target(Target::Training).unwrap());
        // Held-out targets depend only on their index, whatever was asked before.
        let h5 = b.held_out(5);
        assert_eq!(paper(9).held_out(5), h5);
        assert_eq!(held_out_targets(&ws, 6)[5], h5);
        b.target(Target::HeldOut(2)).unwrap();
        assert_eq!(b.target_position(), Some(held_out_targets(&ws, 3)[2]));
        // Asking for held-out targets does not move the training stream.
        a.target(Target::Training).unwrap();
        b.target(Target::Training).unwrap();
        assert_eq!(a.target_position(), b.target_position());
    }

    #[test]
    fn a_move_is_seen_where_the_eyes_see_the_end_effector() {
        let mut w = paper(0);
        let theta = [0.1, 0.6, -0.9, -0.6, -0.3];
        let v = w.move_to(&theta).unwrap();
        let x = w.body().end_effector(&theta);
        assert_eq!(w.effector_position(), Some(x));
        assert_eq!(v, w.eyes().see(x));
        assert_eq!(w.image_scale(), 1.0);
    }
}
