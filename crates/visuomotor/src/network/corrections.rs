//! ReachTrace with learning off and as many visual corrections as help: the gross move to the
//! winner's `theta_s`, then eq. (1)'s fine move `theta_1 = theta_s + A_s (u - v_i)`, then, with
//! the same `A_s` and what the cameras saw after the last move, `theta_k = theta_{k-1} + A_s (u -
//! v_{k-1})` ([`world::ReachTrace::run`]: each step clamped into the joint limits, undone when it
//! does not help). The map is not touched.

use world::{Corrections, Image, ReachTrace, World, WorldError};

use super::Network;
use crate::equations;
use crate::params::Rule;
use crate::topology::Topology;

impl<T: Topology> Network<T> {
    /// Reaches the target the cameras see at `u` (world units) with learning off, with up to
    /// `corrections.max` visual corrections after the gross move, each `theta_k = theta_{k-1} +
    /// A_s (u - v_{k-1})` (the first is eq. (1)'s fine move; under the old rule it starts from
    /// `w_s`, as its fine move does). `out` holds every step, its images in the map's
    /// coordinates ([`Network::as_seen`]); with [`Corrections::PAPER`] its final posture is the
    /// fine move of a trial with learning off, to the bit.
    ///
    /// # Errors
    /// When the world fails or answers a non-finite image (`out` holds the steps made).
    ///
    /// # Panics
    /// If the world's joint count differs from the network's.
    pub fn reach_corrected<W: World + ?Sized>(
        &self,
        world: &mut W,
        u: &Image,
        corrections: &Corrections,
        out: &mut ReachTrace,
    ) -> Result<(), WorldError> {
        assert_eq!(
            world.joint_count(),
            self.joints,
            "the world's joint count differs from the network's"
        );
        let u = self.as_seen(u);
        let s = self.winner(&u);
        out.winner = Some(s);
        let (a_s, w_s, old) = (self.a(s), self.w[s], self.params.rule == Rule::Old);
        let view = |v: &Image| self.as_seen(v);
        out.run(
            world,
            u,
            self.theta(s),
            corrections,
            self.stats.trials,
            view,
            |k, v, step| {
                let from = if k == 1 && old { &w_s } else { v };
                equations::fine_move(a_s, &u, from, step);
            },
        )
    }
}
