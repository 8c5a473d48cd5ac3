//! [`Traced`]: a world that remembers, for measuring, what it showed and where things truly were
//! after every move since the last target it showed.

use glam::DVec3;
use world::{GroundTruth, Image, Target, World};

/// One move of a [`Traced`] world: what the cameras saw (world units) and where the end
/// effector truly was (when the world knows).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Move {
    /// The image of the end effector (`None`: not seen).
    pub seen: Option<Image>,
    /// Its true position, metres.
    pub position: Option<DVec3>,
}

/// A world that keeps the image and true position of the target it last showed and of the end
/// effector after every move since; the learner drives it as it drives the world inside.
#[derive(Clone, Debug)]
pub struct Traced<W> {
    /// The world.
    pub world: W,
    target: Option<Image>,
    target_position: Option<DVec3>,
    moves: Vec<Move>,
}

impl<W: World + GroundTruth> Traced<W> {
    /// `world`, traced.
    pub fn new(world: W) -> Self {
        Self {
            world,
            target: None,
            target_position: None,
            moves: Vec::with_capacity(8),
        }
    }

    /// The image of the target last shown.
    pub(crate) fn target_image(&self) -> Option<Image> {
        self.target
    }
    /// Where the target last shown truly is.
    pub fn target_position(&self) -> Option<DVec3> {
        self.target_position
    }
    /// The moves since the target was shown, in order.
    pub fn moves(&self) -> &[Move] {
        &self.moves
    }
    /// Forgets the moves (a reach of the same target starts afresh).
    pub fn clear_moves(&mut self) {
        self.moves.clear();
    }
}

impl<W: World + GroundTruth> World for Traced<W> {
    type Error = W::Error;

    fn joint_count(&self) -> usize {
        self.world.joint_count()
    }
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        self.world.joint_limits()
    }
    fn image_scale(&self) -> f64 {
        self.world.image_scale()
    }

    #[inline]
    fn target(&mut self, which: Target) -> Result<Option<Image>, Self::Error> {
        self.moves.clear();
        let u = self.world.target(which)?;
        self.target = u;
        self.target_position = self.world.target_position();
        Ok(u)
    }

    #[inline]
    fn move_to(&mut self, posture: &[f64]) -> Result<Option<Image>, Self::Error> {
        let seen = self.world.move_to(posture)?;
        self.moves.push(Move {
            seen,
            position: self.world.effector_position(),
        });
        Ok(seen)
    }
}
